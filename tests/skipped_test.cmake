# evade_add_skipped_test(NAME REASON): registers NAME as a test that reports SKIPPED with REASON
# (CTest SKIP_RETURN_CODE 77), so a machine without a tool shows what it did not test instead of
# dropping the test. With CI=true in the environment (.ci/run) it fails instead: CI runs after
# scripts/setup.sh, which installs every tool.
function(evade_add_skipped_test name reason)
  add_test(NAME ${name}
    COMMAND sh -c "echo \"SKIPPED: $1\"; if [ \"$CI\" = true ]; then echo 'CI=true: set-up installs this tool, so a skip is a failure'; exit 1; fi; exit 77"
            evade_skip "${reason}")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()
