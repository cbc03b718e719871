# sehdr characterize: the analysis on synthetic series, the command against the
# analytic values and against the EMVA 1288 reference implementation.
sehdr_add_test(test_characterize SOURCES test_characterize.cpp test_emva_reference.cpp test_characterize_analysis.cpp LIBS sehdr_app)
target_compile_definitions(test_characterize PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
