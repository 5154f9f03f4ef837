# The studio's browser test (label e2e): Playwright (npm playwright-core, locked in package-lock.json)
# driving Debian's /usr/bin/chromium against `jointsynth studio` on a phantom. Skips cleanly (exit 77)
# without node, chromium or the npm package. Screenshots and timings land in
# <build>/tests/tools/studio_e2e/artefacts. Under CI=true (.ci/run) a missing piece fails instead (run_e2e.sh).
add_test(NAME studio_e2e
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/studio_e2e/run_e2e.sh ${CMAKE_CURRENT_BINARY_DIR}/studio_e2e $<TARGET_FILE:jointsynth>)
set_tests_properties(studio_e2e PROPERTIES LABELS e2e SKIP_RETURN_CODE 77 TIMEOUT 600)
