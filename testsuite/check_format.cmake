# Fails when a C++ source of the project is not clang-format clean.
file(GLOB_RECURSE sources
  ${SOURCE_DIR}/core/*.cpp ${SOURCE_DIR}/core/*.hpp
  ${SOURCE_DIR}/python_bindings/*.cpp ${SOURCE_DIR}/python_bindings/*.hpp
  ${SOURCE_DIR}/testsuite/*.cpp ${SOURCE_DIR}/maintainer/*.cpp)
execute_process(COMMAND ${CLANG_FORMAT} --dry-run -Werror ${sources} RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "clang-format: the files above need formatting (clang-format -i <file>)")
endif()
