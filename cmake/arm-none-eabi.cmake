# Toolchain: bare-metal Cortex-M4F with the single-precision FPU, hard-float ABI, Debian's gcc-arm-none-eabi.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "nm")
# A bare-metal compiler cannot link a test executable without a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(SOFTJOINT_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${SOFTJOINT_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${SOFTJOINT_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -Wno-psabi")
set(CMAKE_ASM_FLAGS_INIT "${SOFTJOINT_CPU_FLAGS} -x assembler-with-cpp")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SOFTJOINT_CPU_FLAGS} -Wl,--gc-sections -nostartfiles --specs=nano.specs --specs=nosys.specs")

# Eigen's asserts would pull in fprintf (and with it malloc); the firmware build relies on tested host code.
# Matrix products are coefficient-based at every size: from 20x20 up Eigen would use its cache-blocked GEMM,
# whose workspace path links malloc even for fixed-size operands (the heap link check of tests/firmware rejects
# that), and which gains nothing on a core without SIMD. Blocked decompositions (LLT/LU above 32x32, LU solves
# with a matrix right-hand side, SelfAdjointEigenSolver) link malloc too; this define does not help there.
add_compile_definitions(NDEBUG EIGEN_NO_DEBUG EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=1000000)

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
