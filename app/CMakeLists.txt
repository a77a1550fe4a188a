# fescycle: the command-line / GUI entry point. Wiring only; the work is in the engine.
file(GLOB FES_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(fescycle ${FES_APP_SOURCES})
target_link_libraries(fescycle PRIVATE fescycle_devices fescycle_engine fes_warnings Qt6::Core Qt6::Gui Qt6::Svg)
target_compile_definitions(fescycle PRIVATE FES_VERSION="${PROJECT_VERSION}"
  FES_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
install(TARGETS fescycle RUNTIME DESTINATION bin)
