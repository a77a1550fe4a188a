# fescycle: the command-line / GUI entry point. Wiring only; the work is in the engine.
# the wizard (fescycle_ui) needs Qt Widgets here too: Qt's imported targets are per directory
find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets)
file(GLOB FES_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(fescycle ${FES_APP_SOURCES})
target_link_libraries(fescycle PRIVATE fescycle_ui fescycle_dds fescycle_devices fescycle_engine fes_warnings Qt6::Core Qt6::Gui
                      Qt6::Widgets Qt6::Svg)
target_compile_definitions(fescycle PRIVATE FES_VERSION="${PROJECT_VERSION}"
  FES_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
fes_precompile(fescycle ${FES_PCH_ENGINE} <nlohmann/json.hpp> <QCommandLineParser>
               <QCoreApplication> <QDir> <QString> <QStringList>)
install(TARGETS fescycle RUNTIME DESTINATION bin)
add_subdirectory(bike_sim)
add_subdirectory(stim_bridge)
