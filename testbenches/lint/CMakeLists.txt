# Source-format check (scripts/lint.sh --format against .clang-format). Off by default until
# the whole tree has been formatted once; then configure with -DSEHDR_FORMAT_CHECK=ON (CI).
option(SEHDR_FORMAT_CHECK "register the clang-format check of every tracked source as a ctest" OFF)
if(SEHDR_FORMAT_CHECK)
  add_test(NAME lint:format COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/lint.sh --format
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(lint:format PROPERTIES TIMEOUT 300 LABELS lint)
endif()
