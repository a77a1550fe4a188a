# One QtTest executable per UI unit: tests/ui/test_<unit>.cpp, run offscreen
# (QT_QPA_PLATFORM=offscreen), driving the real widgets.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
file(GLOB FES_UI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(test_source IN LISTS FES_UI_TESTS)
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  set_target_properties(${test_name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${test_name} PRIVATE fescycle_ui Qt6::Test fes_warnings)
  target_compile_definitions(${test_name} PRIVATE
    FES_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
  add_test(NAME ${test_name} COMMAND ${test_name})
  set_tests_properties(${test_name} PROPERTIES TIMEOUT 600
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endforeach()

# test_therapist_workspace runs `fescycle --headless` to make the project it opens, and a
# second one to write it while the workspace reads it.
if(TARGET test_therapist_workspace)
  target_compile_definitions(test_therapist_workspace PRIVATE FES_BIN="$<TARGET_FILE:fescycle>")
  add_dependencies(test_therapist_workspace fescycle)
endif()

# test_wizard_killed runs the real binary (`fescycle --gui --screenshots`), kills it with
# FESCYCLE_TEST_KILL_AT and continues the rider in-process.
if(TARGET test_wizard_killed)
  target_compile_definitions(test_wizard_killed PRIVATE FES_BIN="$<TARGET_FILE:fescycle>")
  add_dependencies(test_wizard_killed fescycle)
endif()

# test_wizard_dds_rig runs the bike simulator (`fescycle-bike-sim`) as a child on its own DDS
# domain and rides the wizard's sessions on it.
if(TARGET test_wizard_dds_rig)
  target_compile_definitions(test_wizard_dds_rig PRIVATE
    FES_BIKE_SIM_BIN="$<TARGET_FILE:fescycle-bike-sim>")
  add_dependencies(test_wizard_dds_rig fescycle-bike-sim)
  set_tests_properties(test_wizard_dds_rig PROPERTIES TIMEOUT 120 LABELS dds RUN_SERIAL ON)
endif()

# test_wizard_crash_campaign runs itself again as the wizard process it kills (child mode)
# and reads the project file as SQL after every kill.
if(TARGET test_wizard_crash_campaign)
  target_link_libraries(test_wizard_crash_campaign PRIVATE SQLite::SQLite3)
endif()
