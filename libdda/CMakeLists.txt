# libdda: the one shared library. Sources are picked up per concern folder.
file(GLOB_RECURSE LIBDDA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(DDA_SOLVER_ONLY)
  # What dda-run needs from a BLK: no blocks cut from rasters, no terrain from DEMs or meshes, no
  # post-processing (GDAL, assimp, zlib, plots), no sweep merge (GeoTIFF maps).
  list(FILTER LIBDDA_SOURCES EXCLUDE REGEX "/libdda/(cut|terrain|post|sweep)/")
  list(FILTER LIBDDA_SOURCES EXCLUDE REGEX "/libdda/(io/(raster|mesh_reader|vector_polygon)|util/gdal)\\.cpp$")
endif()
add_library(dda SHARED ${LIBDDA_SOURCES})
target_include_directories(dda PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(DDA_SOLVER_ONLY)
  target_link_libraries(dda PUBLIC Eigen3::Eigen PRIVATE CHOLMOD::CHOLMOD)
else()
  target_link_libraries(dda PUBLIC Eigen3::Eigen PRIVATE GDAL::GDAL assimp::assimp CHOLMOD::CHOLMOD ZLIB::ZLIB)
endif()
# Threads of a step (util/parallel.h): GCC's OpenMP (libgomp, Debian's gcc). Public, so that
# headers see _OPENMP as the library does.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(dda PUBLIC OpenMP::OpenMP_CXX)
target_compile_definitions(dda PUBLIC DDA_VERSION="${PROJECT_VERSION}")
set_target_properties(dda PROPERTIES OUTPUT_NAME dda)
