cmake_minimum_required(VERSION 3.25)
project(pageturn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(PAGETURN_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(PAGETURN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PAGETURN_BUILD_BENCH "Build the Google Benchmark programs" ON)

# pageturn_add_library(NAME SOURCES ... [PUBLIC libs...] [PRIVATE libs...]): one
# library per layer, pageturn_NAME with the alias pageturn::NAME, included from the
# source root, with the project's warnings.
function(pageturn_add_library name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(pageturn_${name} ${L_SOURCES})
  add_library(pageturn::${name} ALIAS pageturn_${name})
  target_include_directories(pageturn_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(pageturn_${name} PUBLIC ${L_PUBLIC} PRIVATE pageturn::warnings ${L_PRIVATE})
endfunction()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(warnings)
include(eigen)
include(nlohmann_json)
include(boost)
include(spdlog)

add_subdirectory(models)
add_subdirectory(protocol)
add_subdirectory(cache)
add_subdirectory(server)
add_subdirectory(cli)
add_subdirectory(tools)

if(PAGETURN_BUILD_TESTS)
  enable_testing()
  include(gtest)
  add_subdirectory(tests)
endif()
if(PAGETURN_BUILD_BENCH)
  include(benchmark)
  add_subdirectory(bench)
endif()
