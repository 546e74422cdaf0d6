# One GoogleTest executable per suite; tests/<layer>/test_<concept>.cpp mirrors
# <layer>/<concept>.cpp. pageturn_add_test(NAME SOURCES... LIBS...)
function(pageturn_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main pageturn::warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "PAGETURN_SOURCE_DIR=${PROJECT_SOURCE_DIR};PAGETURN_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

add_subdirectory(models)
add_subdirectory(protocol)
add_subdirectory(server)
