# fescycle_devices: the rig side of the session ports (engine/session/rig_ports.h): the
# virtual cyclist and the safety layer every stimulation path passes through. No Qt.
file(GLOB FES_DEVICES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
# devices/dds is its own library (below): only the programs that talk DDS link Fast DDS
list(FILTER FES_DEVICES_SOURCES EXCLUDE REGEX "/dds/[^/]*\\.cpp$")
add_library(fescycle_devices STATIC ${FES_DEVICES_SOURCES})
target_include_directories(fescycle_devices PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fescycle_devices PUBLIC fescycle_engine PRIVATE fes_warnings)

include(dds/dds.cmake)
