# What `cmake --install` and `cpack -G DEB` ship (docs/install.md): the tools and contours2dem.sh
# in bin/, libdda in lib/ (the tools' RUNPATH is $ORIGIN/../lib: the tree is relocatable), the
# public headers in include/dda/ (include paths as inside libdda/: "geom/polyhedron.h"), dda-post's
# plotting script in share/landslide-dda/, the docs in share/doc/landslide-dda/ and man pages made
# at build time from each tool's --help by help2man.
set(DDA_TOOLS)
file(GLOB _dda_tool_dirs LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/tools/*)
foreach(dir ${_dda_tool_dirs})
  get_filename_component(n ${dir} NAME)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/main.cpp AND TARGET ${n})  # DDA_SOLVER_ONLY: dda-run only
    list(APPEND DDA_TOOLS ${n})
  endif()
endforeach()

set_target_properties(dda PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS dda ${DDA_TOOLS}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/contours2dem.sh DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/tools/dda-post/dda_plots.py ${PROJECT_SOURCE_DIR}/tools/dda-sweep/sweep_plots.py
  DESTINATION ${CMAKE_INSTALL_DATADIR}/landslide-dda)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/libdda/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dda
  FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
  FILES_MATCHING PATTERN "*.md" PATTERN "TEAM-NOTES.md" EXCLUDE)

# Man pages: help2man runs each built tool's --help and --version.
set(DDA_MAN_asc2obj "DEM raster to the ordered blocky topography (OBT) as one closed block in OBJ")
set(DDA_MAN_obj2blk "terrain OBJ and landslide blocks to a BLK block file")
set(DDA_MAN_cutblocks "cut landslide blocks out of the terrain of a BLK")
set(DDA_MAN_dda-run "3D-DDA time stepping of a BLK scene, results as JSON lines")
set(DDA_MAN_dda-post "dda-run results to ParaView, CSV, GeoTIFF, GeoPackage, QGIS and pictures")
set(DDA_MAN_contours2dem.sh "contour lines to a DEM raster, keeping the CRS")
find_program(DDA_HELP2MAN help2man)
if(DDA_HELP2MAN)
  set(_dda_man)
  foreach(t ${DDA_TOOLS} contours2dem.sh)
    if(t STREQUAL "contours2dem.sh")
      set(exe ${PROJECT_SOURCE_DIR}/scripts/contours2dem.sh)
      set(dep ${exe})
    else()
      set(exe $<TARGET_FILE:${t}>)
      set(dep ${t})
    endif()
    if(NOT DEFINED DDA_MAN_${t})
      set(DDA_MAN_${t} "a landslide-dda tool")
    endif()
    add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/man/${t}.1
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
      COMMAND ${DDA_HELP2MAN} --no-info --no-discard-stderr --section=1 --source=landslide-dda
              "--name=${DDA_MAN_${t}}" --output=${CMAKE_BINARY_DIR}/man/${t}.1 ${exe}
      DEPENDS ${dep} VERBATIM)
    list(APPEND _dda_man ${CMAKE_BINARY_DIR}/man/${t}.1)
  endforeach()
  add_custom_target(man-pages ALL DEPENDS ${_dda_man})
  install(FILES ${_dda_man} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(WARNING "help2man not found: no man pages are built or installed (bash scripts/install-deps.sh installs it)")
endif()

# The Debian package: cpack -G DEB (scripts/check_install.sh builds one and installs it into a
# temporary root).
set(CPACK_PACKAGE_NAME landslide-dda)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "DEM rasters to 3D-DDA landslide simulations and results")
set(CPACK_PACKAGE_CONTACT "landslide-dda developers <landslide-dda@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, python3-gdal, gdal-bin")
include(CPack)
