# fescycle-bike-sim: the virtual cyclist behind the Fast DDS device bus (devices/dds), as a
# bike and stimulator would appear to fescycle --devices dds.
add_executable(fescycle-bike-sim main.cpp bike_sim.cpp bike_sim_options.cpp)
target_include_directories(fescycle-bike-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fescycle-bike-sim PRIVATE fescycle_dds fescycle_devices fescycle_engine
                      fes_warnings)
target_compile_definitions(fescycle-bike-sim PRIVATE
  FES_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
install(TARGETS fescycle-bike-sim RUNTIME DESTINATION bin)
