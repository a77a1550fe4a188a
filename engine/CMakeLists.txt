# fescycle_engine: the plain C++20 library (no Qt). One folder per area; the file list
# of each folder reads like its table of contents.
file(GLOB FES_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(fescycle_engine STATIC ${FES_ENGINE_SOURCES})
target_include_directories(fescycle_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fescycle_engine
  PUBLIC Eigen3::Eigen
  PRIVATE fes_warnings fes_bullet nlohmann_json::nlohmann_json SQLite::SQLite3)
fes_precompile(fescycle_engine ${FES_PCH_ENGINE})
