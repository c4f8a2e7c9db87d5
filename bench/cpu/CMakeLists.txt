# SPDX-License-Identifier: BSD-3-Clause
# The machine's own scaling ceiling, beside the OpenMP backend's
# (scripts/device/run_cpu_scaling.sh).
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_executable(cpu_ceiling cpu_ceiling.cxx)
target_compile_features(cpu_ceiling PRIVATE cxx_std_17)
target_link_libraries(cpu_ceiling PRIVATE OpenMP::OpenMP_CXX)
