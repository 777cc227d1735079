# Each tests/bench/<module>_bench.cpp is one Google Benchmark executable, built with the suite but
# not run by CTest: run build/release/tests/bench/<module>_bench to print the figures.
file(GLOB BEATSIM_BENCHES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
foreach(src ${BEATSIM_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  beatsim_benchmark(NAME ${name} SOURCES ${src}
    DEPS beatsim::mesh beatsim::fem beatsim::vision beatsim::twin beatsim::haptic beatsim::session
         beatsim::reference $<$<BOOL:${BEATSIM_WITH_VTK}>:beatsim::session_view>)
endforeach()
