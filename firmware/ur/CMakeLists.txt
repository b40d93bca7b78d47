# firmware/ur/: the firmware on a Linux host driving a UR e-Series over RTDE (docs/ur_rtde.md).
#   evade_ur        the RTDE HAL, the perception receiver, the program contract, the run loop
#   evade-ur        the application (`evade-ur run ...`)
#   evade_control.script  the URScript program it uploads
# evade-ur takes its firmware configuration the way `evade eval --controller firmware:` does
# (model check, APF and filter parameter files), so it links evade_train; MuJoCo is linked but
# never used at run time.
find_package(CLI11 REQUIRED)
add_library(evade_ur STATIC src/ur_contract.cpp src/obstacle_receiver.cpp src/cycle_log.cpp
                            src/ur_run.cpp)
find_package(Threads REQUIRED)
add_library(evade::ur ALIAS evade_ur)
target_include_directories(evade_ur PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evade_ur PUBLIC evade::rtde evade_firmware Threads::Threads)
evade_warnings(evade_ur)

add_executable(evade-ur src/evade_ur_main.cpp)
target_link_libraries(evade-ur PRIVATE evade_ur evade::train CLI11::CLI11)
target_compile_definitions(evade-ur PRIVATE EVADE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
evade_warnings(evade-ur)
