file(GLOB BEATSIM_VISION_UNIT_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
beatsim_test(NAME vision_unit_tests LABEL unit
  SOURCES ${BEATSIM_VISION_UNIT_TESTS}
  DEPS beatsim::vision beatsim::twin)
file(GLOB BEATSIM_VISION_INTEGRATION_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_itest.cpp")
if(BEATSIM_VISION_INTEGRATION_TESTS)
  beatsim_test(NAME vision_integration_tests LABEL integration
    SOURCES ${BEATSIM_VISION_INTEGRATION_TESTS}
    DEPS beatsim::vision beatsim::twin)
endif()
