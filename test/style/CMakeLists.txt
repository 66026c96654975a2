# The tree's sources formatted as .clang-format asks (scripts/check_format.sh: skips, saying why,
# without clang-format 14 or git, unless VIO_REQUIRE_CLANG_FORMAT=1 as in .ci/run).
add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format_check PROPERTIES SKIP_REGULAR_EXPRESSION "VIO_SKIP:" LABELS style)
