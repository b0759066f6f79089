# ctest -P script: installs the build tree into a temporary prefix, then configures, builds and
# runs the installed copy of examples/api (share/subdiv/examples/api) against it with
# find_package(subdiv), as another project would.
set(prefix ${BINARY_DIR}/Testing/install-prefix)
set(consumer ${BINARY_DIR}/Testing/install-consumer)
file(REMOVE_RECURSE ${prefix} ${consumer})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN} failed (${rc}):\n${out}\n${err}")
  endif()
  message("${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${prefix}/share/subdiv/examples/api -B ${consumer} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${consumer})
run(${consumer}/refine_chaikin)
if(NOT EXISTS ${prefix}/bin/subdiv)
  message(FATAL_ERROR "the CLI was not installed")
endif()
run(${prefix}/bin/subdiv --version)
