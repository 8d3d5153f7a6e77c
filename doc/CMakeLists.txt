# The Sphinx user guide, built with warnings as errors as part of the test suite.
find_program(SPHINX_BUILD sphinx-build REQUIRED)
add_test(NAME docs
  COMMAND ${SPHINX_BUILD} -W --keep-going -q -b html -d ${CMAKE_CURRENT_BINARY_DIR}/doctrees
          ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/html)
set_tests_properties(docs PROPERTIES LABELS docs)
