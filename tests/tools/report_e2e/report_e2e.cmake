# The result pages' browser test (label e2e): a default-method run (simulate with its report), a 3 × 3
# range-of-motion map and an in-vivo comparison of two cubes, each index.html opened in Debian's
# /usr/bin/chromium through Playwright (npm playwright-core, the same locked version as the studio's
# test, tests/tools/studio_e2e/package-lock.json). Checks that every image loads, that no text leaves
# its container (bounding boxes), that every plot's text lies inside its SVG with a unit on every y
# axis, and that the pages log no console error. Skips cleanly (exit 77) without node, chromium or the
# npm package. Screenshots land in <build>/tests/tools/report_e2e.
add_test(NAME report_e2e
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/report_e2e/run_e2e.sh ${CMAKE_CURRENT_BINARY_DIR}/report_e2e
          $<TARGET_FILE:jointsynth> ${PROJECT_SOURCE_DIR}/scenes/cube_over_sphere.toml)
set_tests_properties(report_e2e PROPERTIES LABELS e2e SKIP_RETURN_CODE 77 TIMEOUT 600)
