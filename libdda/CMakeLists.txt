# libdda: the one shared library. Sources are picked up per concern folder.
file(GLOB_RECURSE LIBDDA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dda SHARED ${LIBDDA_SOURCES})
target_include_directories(dda PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dda PUBLIC Eigen3::Eigen PRIVATE GDAL::GDAL assimp::assimp CHOLMOD::CHOLMOD ZLIB::ZLIB)
# Threads of a step (util/parallel.h): GCC's OpenMP (libgomp, Debian's gcc). Public, so that
# headers see _OPENMP as the library does.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(dda PUBLIC OpenMP::OpenMP_CXX)
target_compile_definitions(dda PUBLIC DDA_VERSION="${PROJECT_VERSION}")
set_target_properties(dda PROPERTIES OUTPUT_NAME dda)
