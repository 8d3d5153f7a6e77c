# Fails when clang-tidy (checks in /.clang-tidy) reports anything in the project's own sources.
file(GLOB_RECURSE sources ${SOURCE_DIR}/core/*.cpp ${SOURCE_DIR}/python_bindings/*.cpp)
set(failed "")
foreach(source IN LISTS sources)
  execute_process(
    COMMAND ${CLANG_TIDY} -p ${BUILD_DIR} --quiet --warnings-as-errors=*
            "--header-filter=${SOURCE_DIR}/(core|python_bindings)/.*" ${source}
    RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_QUIET)
  if(NOT result EQUAL 0)
    message("${output}")
    list(APPEND failed ${source})
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "clang-tidy found problems in: ${failed}")
endif()
