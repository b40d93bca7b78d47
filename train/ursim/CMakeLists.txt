# train/ursim/: evade-ursim, the benchmark's MuJoCo UR5e behind RTDE, the secondary interface
# and a perception sender (docs/ur_rtde.md). Host side: links evade_train (the one simulator).
find_package(CLI11 REQUIRED)
add_executable(evade-ursim ursim_main.cpp sim_controller.cpp script_listener.cpp
                           ${PROJECT_SOURCE_DIR}/train/cli/output_file.cpp)
target_include_directories(evade-ursim PRIVATE ${PROJECT_SOURCE_DIR}/train)
target_link_libraries(evade-ursim PRIVATE evade::train evade_ur evade::rtde CLI11::CLI11)
evade_warnings(evade-ursim)
