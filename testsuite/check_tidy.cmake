# Fails when clang-tidy (checks in /.clang-tidy) reports anything in the project's own sources.
# Two files at a time (the suite runs its tests one after another on a 2-core machine): an
# execute_process with two COMMANDs runs them concurrently; a file that fails is checked again
# alone to print its findings.
file(GLOB_RECURSE sources ${SOURCE_DIR}/core/*.cpp ${SOURCE_DIR}/python_bindings/*.cpp)
set(tidy ${CLANG_TIDY} -p ${BUILD_DIR} --quiet --warnings-as-errors=*
         "--header-filter=${SOURCE_DIR}/(core|python_bindings)/.*")
set(failed "")
list(LENGTH sources count)
set(index 0)
while(index LESS count)
  list(GET sources ${index} first)
  math(EXPR next "${index} + 1")
  set(batch ${first})
  if(next LESS count)
    list(GET sources ${next} second)
    list(APPEND batch ${second})
    execute_process(COMMAND ${tidy} ${first} COMMAND ${tidy} ${second}
                    RESULTS_VARIABLE results OUTPUT_QUIET ERROR_QUIET)
  else()
    execute_process(COMMAND ${tidy} ${first} RESULTS_VARIABLE results OUTPUT_QUIET ERROR_QUIET)
  endif()
  foreach(source result IN ZIP_LISTS batch results)
    if(NOT result EQUAL 0)
      execute_process(COMMAND ${tidy} ${source} RESULT_VARIABLE again OUTPUT_VARIABLE output
                      ERROR_QUIET)
      if(NOT again EQUAL 0)
        message("${output}")
        list(APPEND failed ${source})
      endif()
    endif()
  endforeach()
  math(EXPR index "${index} + 2")
endwhile()
if(failed)
  message(FATAL_ERROR "clang-tidy found problems in: ${failed}")
endif()
