# Applications (models/app): the commands' analysis parts and runners.
sehdr_add_test(test_characterize SOURCES test_characterize.cpp test_emva_reference.cpp test_characterize_analysis.cpp LIBS sehdr_app)
target_compile_definitions(test_characterize PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
sehdr_add_test(test_redistribution SOURCES test_redistribution_command.cpp LIBS sehdr_app)
