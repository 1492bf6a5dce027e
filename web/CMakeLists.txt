# The pilot front end (docs/PILOT.md "Front end"): TypeScript + three.js from
# npm (web/package-lock.json), bundled by esbuild into ${CMAKE_BINARY_DIR}/web,
# which `afford pilot` serves. Optional: without node and npm the C++ project
# builds as before and this part is skipped with one line.
find_program(AFFORD_NODE node)
find_program(AFFORD_NPM npm)
if(NOT AFFORD_NODE OR NOT AFFORD_NPM)
  message(STATUS "afford_web: node or npm not found; the pilot front end (web/) is not built")
  return()
endif()

set(AFFORD_WEB_OUT ${CMAKE_BINARY_DIR}/web)
# npm writes node_modules/.package-lock.json on every install: `npm ci` runs
# when it is missing or older than the lockfile.
set(web_stamp ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.package-lock.json)
add_custom_command(OUTPUT ${web_stamp}
  COMMAND ${AFFORD_NPM} ci --no-audit --no-fund --loglevel=error
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${CMAKE_CURRENT_SOURCE_DIR}/package.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "npm ci (web/)")
file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
add_custom_command(OUTPUT ${AFFORD_WEB_OUT}/app.js ${AFFORD_WEB_OUT}/index.html ${AFFORD_WEB_OUT}/app.css
  COMMAND ${AFFORD_NODE} build.mjs --outdir ${AFFORD_WEB_OUT}
  DEPENDS ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${web_stamp}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Bundling the pilot front end into ${AFFORD_WEB_OUT}")
add_custom_target(afford_web ALL DEPENDS ${AFFORD_WEB_OUT}/app.js)

include(GNUInstallDirs)
install(DIRECTORY ${AFFORD_WEB_OUT}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/afford/web OPTIONAL)

# The page end to end in headless chromium against the mock server
# (scripts/test-web; skipped without node, npm or chromium).
if(AFFORD_BUILD_TESTS)
  add_test(NAME pilot_web_e2e_mock COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-web ${AFFORD_WEB_OUT})
  set_tests_properties(pilot_web_e2e_mock PROPERTIES SKIP_RETURN_CODE 77 LABELS pilot TIMEOUT 600 RESOURCE_LOCK chromium
    ENVIRONMENT "ARTEFACTS=${CMAKE_BINARY_DIR}/web-artefacts")
  # The same page against the real `afford pilot` (scripts/test-pilot) on the
  # door world: validate Lean on the door (primitive 1) and see it confirmed
  # (the locked left leaf holds); and on walkman, the flow of issue 11: select
  # T1 (a click where the pipe lies: perception makes a cylinder or a plane strip
  # of it, depending on the frame's noise), remove, nudge, execute, success.
  add_test(NAME pilot_web_e2e COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-pilot $<TARGET_FILE:afford> ${AFFORD_WEB_OUT})
  set_tests_properties(pilot_web_e2e PROPERTIES SKIP_RETURN_CODE 77 LABELS pilot TIMEOUT 900 RESOURCE_LOCK chromium
    ENVIRONMENT "ARTEFACTS=${CMAKE_BINARY_DIR}/web-artefacts-door;PILOT_WORLD=door;PILOT_PRIMITIVE=1;PILOT_AFFORDANCE=Lean;PILOT_OAC=validate-lean;PILOT_EXPECT=confirmed")
  add_test(NAME pilot_web_e2e_walkman COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-pilot $<TARGET_FILE:afford> ${AFFORD_WEB_OUT})
  set_tests_properties(pilot_web_e2e_walkman PROPERTIES SKIP_RETURN_CODE 77 LABELS pilot TIMEOUT 900 RESOURCE_LOCK chromium
    ENVIRONMENT "ARTEFACTS=${CMAKE_BINARY_DIR}/web-artefacts-walkman;PILOT_WORLD=walkman;PILOT_POINT=1.2,0.7,0.93;PILOT_AFFORDANCE=Lift;PILOT_OAC=remove;PILOT_EXPECT=success")
endif()
