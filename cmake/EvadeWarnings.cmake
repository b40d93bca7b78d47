# evade_warnings(TARGET): zero-warning policy for our own code (-Wall -Wextra -Werror).
# Applied per target so third-party headers (MuJoCo, Eigen, Ceres) are included as SYSTEM.
function(evade_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
endfunction()
