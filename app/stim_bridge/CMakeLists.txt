# fescycle-stim-bridge: the Hasomed RehaStim1 (devices/rehastim, ScienceMode1 on a serial
# port) behind the Fast DDS device bus (devices/dds), as fescycle --devices dds sees it.
add_executable(fescycle-stim-bridge main.cpp stim_bridge.cpp stim_bridge_options.cpp)
target_include_directories(fescycle-stim-bridge PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fescycle-stim-bridge PRIVATE fescycle_dds fescycle_devices fes_warnings)
target_compile_definitions(fescycle-stim-bridge PRIVATE
  FES_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
install(TARGETS fescycle-stim-bridge RUNTIME DESTINATION bin)
