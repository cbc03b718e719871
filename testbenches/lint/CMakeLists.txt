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

# clang-tidy (.clang-tidy) on the translation units changed since the merge base with main and
# on every unit including a changed header: keeps the tree tidy-clean at the cost of the
# changed files only (the whole tree, ~45 CPU minutes, is `scripts/lint.sh --tidy`). Opt-in:
# -DSEHDR_TIDY_CHECK=ON (and SEHDR_TIDY_BASE=<ref> for another base than main).
find_program(SEHDR_CLANG_TIDY NAMES clang-tidy clang-tidy-14)
option(SEHDR_TIDY_CHECK "register clang-tidy on the sources changed since SEHDR_TIDY_BASE as a ctest" OFF)
set(SEHDR_TIDY_BASE "main" CACHE STRING "git ref the lint:tidy test compares against")
if(SEHDR_TIDY_CHECK AND SEHDR_CLANG_TIDY)
  add_test(NAME lint:tidy COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/lint.sh --tidy --changed ${SEHDR_TIDY_BASE}
           -B ${CMAKE_BINARY_DIR} -j 2
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(lint:tidy PROPERTIES TIMEOUT 3600 LABELS lint)
elseif(SEHDR_TIDY_CHECK)
  message(STATUS "clang-tidy not found: the lint:tidy test is not registered")
endif()
