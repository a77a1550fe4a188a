# fescycle_ui: the Qt Widgets front end — the setup wizard (ui/wizard/), reusable widgets
# (ui/widgets/: PatternDial, RigView, charts) and, later, the therapist's workspace.
# Depends on devices/ and engine/ only; the engine never sees Qt.
find_package(Qt6 6.4 REQUIRED COMPONENTS Widgets Charts Svg)
file(GLOB FES_UI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*.h)
add_library(fescycle_ui STATIC ${FES_UI_SOURCES})
set_target_properties(fescycle_ui PROPERTIES AUTOMOC ON)
target_include_directories(fescycle_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fescycle_ui PUBLIC fescycle_dds fescycle_devices fescycle_engine Qt6::Widgets
                      Qt6::Charts Qt6::Svg PRIVATE fes_warnings)
fes_precompile(fescycle_ui ${FES_PCH_QT_WIDGETS})
