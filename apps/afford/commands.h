// commands.h — the subcommands of the `afford` binary. Each lives in its own
// cmd_*.cc file and receives argv with argv[0] = the subcommand name.
#pragma once

namespace afford::cmd {

int Evaluate(int argc, char** argv);          // afford evaluate        (cmd_evaluate.cc)
int Detect(int argc, char** argv);            // afford detect          (cmd_detect.cc)
int EvalSegmentation(int argc, char** argv);  // afford eval segmentation (cmd_eval_segmentation.cc)
int EvalSynthetic(int argc, char** argv);     // afford eval synthetic  (cmd_eval_synthetic.cc)
int EvalKitchen(int argc, char** argv);       // afford eval kitchen    (cmd_eval_kitchen.cc)
int Memory(int argc, char** argv);            // afford memory ...      (cmd_memory.cc)
int ValidateNext(int argc, char** argv);      // afford validate-next   (cmd_validate_next.cc)
int BenchPerception(int argc, char** argv);   // afford bench perception (cmd_bench_perception.cc)
int BenchHierarchy(int argc, char** argv);    // afford bench hierarchy (cmd_bench_hierarchy.cc)
int EvalTable42(int argc, char** argv);       // afford eval table42    (cmd_eval_table42.cc)
int EvalCeilings(int argc, char** argv);      // afford eval ceilings   (cmd_eval_ceilings.cc)
int SimCapture(int argc, char** argv);        // afford sim capture     (cmd_sim_capture.cc)
int SimValidate(int argc, char** argv);       // afford sim validate    (cmd_sim_validate.cc)
int OacList(int argc, char** argv);           // afford oac list        (cmd_oac.cc)
int OacPropose(int argc, char** argv);        // afford oac propose     (cmd_oac.cc)
int OacRun(int argc, char** argv);            // afford oac run         (cmd_oac.cc)
int OacPddl(int argc, char** argv);           // afford oac pddl        (cmd_oac.cc)
int OacStats(int argc, char** argv);          // afford oac stats       (cmd_oac.cc)
int Run(int argc, char** argv);               // afford run SCENARIO    (cmd_run.cc)
int Pilot(int argc, char** argv);             // afford pilot           (cmd_pilot.cc)
int BenchPilot(int argc, char** argv);        // afford bench pilot     (cmd_bench_pilot.cc)

}  // namespace afford::cmd
