# Catch2 2.13 tests, one executable; tests tagged [slow] get the CTest label "slow"
# and are left out of the default run (ctest -LE slow).
find_package(Catch2 REQUIRED)
include(Catch)
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(DDA_SOLVER_ONLY)
  # Only the tests that need nothing the solver-only build leaves out: none that includes a cut,
  # terrain, post, sweep, raster, mesh or GDAL header or runs a tool other than dda-run.
  set(_kept)
  foreach(src ${TEST_SOURCES})
    file(READ ${src} _text)
    if(NOT _text MATCHES "#include \"(\\.\\./)?(cut|terrain|post|sweep)/|io/(raster|mesh_reader|vector_polygon)\\.h|util/gdal\\.h|raster_test_util|sample_pipeline|fuzz_targets|asc2obj|obj2blk|cutblocks|dda-post|dda-sweep|/obstacles |Makefile\\.pipeline|<gdal|<assimp|<zlib")
      list(APPEND _kept ${src})
    endif()
  endforeach()
  set(TEST_SOURCES ${_kept})
endif()
add_executable(dda_tests ${TEST_SOURCES})
target_link_libraries(dda_tests PRIVATE dda Catch2::Catch2 nlohmann_json::nlohmann_json CHOLMOD::CHOLMOD)
if(NOT DDA_SOLVER_ONLY)
  target_link_libraries(dda_tests PRIVATE GDAL::GDAL assimp::assimp ZLIB::ZLIB)
endif()
target_compile_definitions(dda_tests PRIVATE
  DDA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DDA_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
foreach(t asc2obj obj2blk dda-run dda-post cutblocks dda-sweep)
  if(TARGET ${t})
    add_dependencies(dda_tests ${t})
  endif()
endforeach()
# OMP_NUM_THREADS=1: tests run side by side (ctest -j) on few cores; a run on more threads than
# free cores waits at every parallel region's barrier, and libgomp's waiting threads spin (passive:
# they sleep) (docs/performance.md). Tests that need threads ask for them (run control `threads`).
catch_discover_tests(dda_tests TEST_SPEC "~[slow]" WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                     PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1 ENVIRONMENT_MODIFICATION OMP_WAIT_POLICY=set:passive)
catch_discover_tests(dda_tests TEST_SPEC "[slow]" TEST_PREFIX "slow: " PROPERTIES LABELS slow
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})

if(DDA_SOLVER_ONLY)  # the pipelines, the verification suite and the install need the other tools
  return()
endif()
# The sample pipelines end to end, through Makefile.pipeline, into the build tree.
foreach(site paper-simple maunga-whau maunga-whau-contours)
  add_test(NAME "pipeline: ${site}"
    COMMAND make -s -f Makefile.pipeline SITE=samples/${site} BIN=${CMAKE_BINARY_DIR}/bin
            OUT=${CMAKE_BINARY_DIR}/pipeline/${site}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties("pipeline: ${site}" PROPERTIES LABELS "pipeline;nosan" ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endforeach()

# The verification suite (docs/verification.md) at the documented defaults: every case through the
# real pipeline against its closed form, with the tolerances of issue 10. The dt x penalty sweeps
# and the report are a benchmark: make -f Makefile.pipeline verify. Debian's python3 has numpy.
find_program(DDA_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DDA_PYTHON3)
  find_program(DDA_PYTHON3 python3)
endif()
add_test(NAME "verification: every case at the defaults"
  COMMAND ${DDA_PYTHON3} ${PROJECT_SOURCE_DIR}/verification/suite.py --quick --bin ${CMAKE_BINARY_DIR}/bin
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties("verification: every case at the defaults" PROPERTIES LABELS "verification;nosan" TIMEOUT 900
                     ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")

# The architecture's rules, checked over the sources (no build needed): libdda's folders include
# each other only downwards (README "Layout"), and every code name the docs cite exists.
add_test(NAME "structure: libdda folders include only downwards"
  COMMAND ${DDA_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME "structure: names cited in docs exist in the code"
  COMMAND ${DDA_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_doc_names.py ${PROJECT_SOURCE_DIR})
add_test(NAME "structure: files over 500 lines say why they are one concept"
  COMMAND ${DDA_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_file_sizes.py ${PROJECT_SOURCE_DIR})
set_tests_properties("structure: libdda folders include only downwards" "structure: names cited in docs exist in the code"
  "structure: files over 500 lines say why they are one concept"
  PROPERTIES LABELS "structure;nosan")

# cmake --install into a prefix that is then moved (RUNPATH $ORIGIN/../lib, readelf -d), and
# cpack -G DEB unpacked with dpkg-deb -x: the installed tools run (docs/install.md). Needs
# readelf, dpkg-deb, dpkg-shlibdeps and help2man (scripts/install-deps.sh): "slow", fails without them.
add_test(NAME "install: cmake --install is relocatable and cpack -G DEB installs running tools"
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_install.sh ${CMAKE_BINARY_DIR})
set_tests_properties("install: cmake --install is relocatable and cpack -G DEB installs running tools"
  PROPERTIES LABELS "slow;install;nosan" TIMEOUT 300)
