# Precompiled headers: the standard, Eigen, JSON, GoogleTest and Qt headers that most
# translation units parse, compiled once per group of targets with the same flags. Only
# third-party headers, never the project's own (a changed project header must not rebuild
# everything). On by default for a build without a compiler launcher (CI, a first build);
# off by default with one (ccache: the cache already makes rebuilds fast, and ccache can use
# a PCH only with `sloppiness = pch_defines,time_macros`). FES_PCH=OFF also checks that
# every file includes what it uses.
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(fes_pch_default OFF)
else()
  set(fes_pch_default ON)
endif()
option(FES_PCH "Precompile the third-party headers (faster from-scratch builds)"
       ${fes_pch_default})

# A precompiled header is included before every file of its target, so what it declares is
# visible where the file alone would not see it: an unqualified call can then find a std
# function by argument-dependent lookup (a file's own quoted(std::string) met std::quoted).
# Hence no <filesystem> or JSON (both bring std::quoted) for the engine's files; GoogleTest
# and Qt bring it to every file of theirs anyway.
set(FES_PCH_STD <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio>
    <functional> <map> <memory> <mutex> <numbers> <optional> <random> <set> <sstream>
    <stdexcept> <string> <string_view> <thread> <utility> <vector>)
set(FES_PCH_ENGINE ${FES_PCH_STD} <Eigen/Core>)
set(FES_PCH_GTEST ${FES_PCH_ENGINE} <filesystem> <fstream> <nlohmann/json.hpp> <gtest/gtest.h>)
set(FES_PCH_QT_WIDGETS ${FES_PCH_ENGINE} <QtWidgets>)

# fes_precompile(<target> <header>...): <target> gets its own precompiled header.
function(fes_precompile target)
  if(FES_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# fes_pch_donor(<name> <header>... LINK <lib>...): an object library that only builds a
# precompiled header, with the compile flags that linking <lib>... gives, for many small
# executables with those same flags to share (fes_reuse_pch). Its one source is empty.
function(fes_pch_donor name)
  if(NOT FES_PCH)
    return()
  endif()
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LINK")
  set(anchor ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  file(CONFIGURE OUTPUT ${anchor} CONTENT "// only the precompiled header of ${name}\n")
  add_library(${name} OBJECT ${anchor})
  target_link_libraries(${name} PRIVATE ${arg_LINK})
  target_precompile_headers(${name} PRIVATE ${arg_UNPARSED_ARGUMENTS})
endfunction()

# fes_reuse_pch(<donor> DIRECTORY <dir> LINKING <lib> [NOT_LINKING <regex>]): every
# executable defined in <dir> that links <lib> and nothing matching <regex> uses <donor>'s
# precompiled header. Their compile flags must be those of the donor (GCC checks; an
# unusable PCH is a -Winvalid-pch warning, an error in the ci preset), apart from their own
# -D macros, which the precompiled headers do not use.
function(fes_reuse_pch donor)
  if(NOT FES_PCH)
    return()
  endif()
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "DIRECTORY;LINKING;NOT_LINKING" "")
  get_property(targets DIRECTORY ${arg_DIRECTORY} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    get_target_property(libs ${target} LINK_LIBRARIES)
    if(NOT type STREQUAL "EXECUTABLE" OR NOT arg_LINKING IN_LIST libs)
      continue()
    endif()
    if(arg_NOT_LINKING)
      set(excluded ${libs})
      list(FILTER excluded INCLUDE REGEX "${arg_NOT_LINKING}")
      if(excluded)
        continue()
      endif()
    endif()
    target_precompile_headers(${target} REUSE_FROM ${donor})
  endforeach()
endfunction()
