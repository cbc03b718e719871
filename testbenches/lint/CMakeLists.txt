# Source-format check (scripts/lint.sh --format against .clang-format) over every tracked
# .cpp/.hpp. On by default when clang-format is installed (scripts/bootstrap.sh installs it);
# -DSEHDR_FORMAT_CHECK=OFF drops it.
find_program(SEHDR_CLANG_FORMAT NAMES clang-format clang-format-14)
if(SEHDR_CLANG_FORMAT)
  set(sehdr_format_default ON)
else()
  set(sehdr_format_default OFF)
endif()
option(SEHDR_FORMAT_CHECK "register the clang-format check of every tracked source as a ctest" ${sehdr_format_default})
if(SEHDR_FORMAT_CHECK)
  add_test(NAME lint:format COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/lint.sh --format
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(lint:format PROPERTIES TIMEOUT 300 LABELS lint)
elseif(NOT SEHDR_CLANG_FORMAT)
  message(STATUS "clang-format not found: the lint:format test is not registered")
endif()
