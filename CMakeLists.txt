cmake_minimum_required(VERSION 3.25)
project(fescycle VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Find the FES cycling stimulation pattern with reinforcement learning")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FES_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI)" OFF)
option(FES_BUILD_TESTS "Build the test suite" ON)
option(FES_BUILD_BENCHMARKS "Build fescycle-bench (Google Benchmark)" ON)
set(FES_ARCH "x86-64-v3" CACHE STRING
    "CPU baseline passed as -march (x86-64-v3 = AVX2/FMA; use x86-64 or x86-64-v2 for older CPUs, empty for none)")

# one place for warning flags, shared by every target of the project
add_library(fes_warnings INTERFACE)
target_compile_options(fes_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion -Wnon-virtual-dtor)
if(FES_WARNINGS_AS_ERRORS)
  target_compile_options(fes_warnings INTERFACE -Werror)
endif()
if(FES_ARCH)
  add_compile_options(-march=${FES_ARCH})
endif()
include(cmake/fes_pch.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
# Debian ships float32 and float64 Bullet builds; we use float64 everywhere, which needs
# BT_USE_DOUBLE_PRECISION on every file that includes Bullet (see engine/model/README).
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
add_library(fes_bullet INTERFACE)
list(TRANSFORM BULLET_INCLUDE_DIRS PREPEND "${BULLET_ROOT_DIR}/")
target_include_directories(fes_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_compile_definitions(fes_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(fes_bullet INTERFACE BulletDynamics-float64 BulletCollision-float64
                      LinearMath-float64)
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Svg)

enable_testing()

add_subdirectory(engine)
add_subdirectory(devices)
add_subdirectory(ui)
add_subdirectory(app)
if(FES_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
