# Toolchain: Cortex-M7 with the double-precision FPv5 FPU (e.g. STM32H7 at 480 MHz; QEMU's
# mps2-an500), hard-float ABI, Debian's gcc-arm-none-eabi 12 with newlib-nano.
#   cmake -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi-cortex-m7.cmake ...
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)  # no startup code yet when CMake probes

# -fno-math-errno: std::sqrt is the vsqrt.f32 instruction, without a sqrtf call for errno.
# -ffp-contract=off: FPv5 has fused multiply-add; contraction would change the bits
# (docs/arithmetic.md). FPSCR keeps its reset value: round to nearest, no flush-to-zero.
set(EVADE_M7_ARCH_FLAGS "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${EVADE_M7_ARCH_FLAGS} -ffunction-sections -fdata-sections -ffp-contract=off -fno-math-errno")
set(CMAKE_CXX_FLAGS_INIT "${CMAKE_C_FLAGS_INIT} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${EVADE_M7_ARCH_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${EVADE_M7_ARCH_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
