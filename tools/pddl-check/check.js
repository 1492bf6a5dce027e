// node check.js DOMAIN PROBLEM — parses an afford PDDL domain and problem
// with the strips package's PDDL grammar, searches a plan (breadth first)
// and prints it, one action per line; exits 1 when parsing fails or no plan
// reaches the goal.
const strips = require('strips');
const [domainFile, problemFile] = process.argv.slice(2);
if (!domainFile || !problemFile) {
  console.error('usage: node check.js DOMAIN PROBLEM');
  process.exit(2);
}
strips.verbose = false;
try {
  strips.load(domainFile, problemFile, (domain, problem) => {
    if (!domain || !problem || !domain.actions) {
      console.error('pddl-check: the domain or the problem did not parse');
      process.exit(1);
    }
    const solutions = strips.solve(domain, problem, false);
    if (!solutions || solutions.length === 0 || !solutions[0].path) {
      console.error('pddl-check: no plan reaches the goal');
      process.exit(1);
    }
    console.log(`plan of ${solutions[0].path.length} steps over ${domain.actions.length} actions`);
    for (const step of solutions[0].path) console.log(step);
  });
} catch (e) {
  console.error(`pddl-check: ${e.message.split('\n')[0]}`);
  process.exit(1);
}
