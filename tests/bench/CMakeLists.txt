# scripts/bench-report on its tiny settings: the report, its CSV and its plot.
add_test(NAME BenchReport.TinyRunFillsEveryRowAndPlots
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_report.sh ${PROJECT_BINARY_DIR})
set_tests_properties(BenchReport.TinyRunFillsEveryRowAndPlots PROPERTIES TIMEOUT 600)
