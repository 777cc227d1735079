# The OpenIGTLink server and device: against a client of our own (unit), and against the example
# clients of Debian's openigtlink-examples, built here from the package's sources (integration).
beatsim_test(NAME igtl_unit_tests LABEL unit
  SOURCES server_test.cpp device_test.cpp
  DEPS beatsim::igtl OpenIGTLink::OpenIGTLink)

# Clients that beatsim's authors did not write: compiled from the installed package, never copied.
set(IGTL_EXAMPLES "/usr/share/doc/openigtlink-examples/examples")
set(igtl_example_defs)
foreach(client Receiver/ReceiveClient Tracker/TrackerClient PolyData/PolyDataClient)
  get_filename_component(exe ${client} NAME)
  if(EXISTS "${IGTL_EXAMPLES}/${client}.cxx")
    add_executable(igtl_example_${exe} "${IGTL_EXAMPLES}/${client}.cxx")
    target_link_libraries(igtl_example_${exe} PRIVATE OpenIGTLink::OpenIGTLink)
    target_compile_options(igtl_example_${exe} PRIVATE -w)  # third-party code, as shipped
    list(APPEND igtl_example_defs "IGTL_${exe}=\"$<TARGET_FILE:igtl_example_${exe}>\"")
  endif()
endforeach()
beatsim_test(NAME igtl_client_tests LABEL integration
  SOURCES example_clients_test.cpp
  DEPS beatsim::igtl)
target_compile_definitions(igtl_client_tests PRIVATE ${igtl_example_defs})
foreach(exe ReceiveClient TrackerClient PolyDataClient)
  if(TARGET igtl_example_${exe})
    add_dependencies(igtl_client_tests igtl_example_${exe})
  endif()
endforeach()

# Publish cost, publish-to-receipt latency (our client and ReceiveClient), servo floors under a flood.
if(TARGET igtl_example_ReceiveClient)
  beatsim_benchmark(NAME igtl_bench SOURCES igtl_bench.cpp DEPS beatsim::igtl OpenIGTLink::OpenIGTLink)
  target_compile_definitions(igtl_bench PRIVATE IGTL_ReceiveClient="$<TARGET_FILE:igtl_example_ReceiveClient>")
  add_dependencies(igtl_bench igtl_example_ReceiveClient)
endif()
