# Fuzz targets of every parser a user can feed (libFuzzer: CMakePresets.json "fuzz", clang, only
# these targets), and the unit test that replays tests/fuzz/regressions/<target>/* through the
# same entry functions in every build with tests. The target list is here, once; .ci/fuzz runs
# every fuzz_* executable it finds.
set(BEATSIM_FUZZ_TARGETS scene_yaml rig_yaml tracks_csv scripted_csv session_csv dot_image ssd_image)

if(BEATSIM_FUZZ)
  # The fuzz build compiles only the sources the parsers reach, not the whole modules, so that it
  # builds in minutes; a source a parser comes to need shows as a link error naming it. replay's
  # reader (render/session.cpp) is among them, against VTK's I/O libraries only.
  set(parser_sources
      mesh/scene.cpp mesh/tet_mesh.cpp fem/tracks.cpp haptic/scripted_device.cpp
      vision/rig.cpp vision/rectify.cpp vision/camera.cpp vision/triangulate.cpp vision/blob.cpp
      vision/point_tracker.cpp vision/dot_tracker.cpp vision/ssd_tracker.cpp
      render/session.cpp render/vtk_io.cpp)
  list(TRANSFORM parser_sources PREPEND "${PROJECT_SOURCE_DIR}/")
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
  add_library(beatsim_fuzz_parsers STATIC ${parser_sources})
  target_include_directories(beatsim_fuzz_parsers PUBLIC "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(beatsim_fuzz_parsers PRIVATE BEATSIM_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  target_link_libraries(beatsim_fuzz_parsers PUBLIC Eigen3::Eigen OpenMeshCore ${OpenCV_LIBS}
                                             PRIVATE yaml-cpp ${VTK_LIBRARIES})
  beatsim_flags(beatsim_fuzz_parsers)
  # Clang's -Wdouble-promotion also flags float-to-double initialisations that GCC (the project's
  # compiler, whose builds keep every warning an error) accepts.
  set_source_files_properties("${PROJECT_SOURCE_DIR}/vision/ssd_tracker.cpp" PROPERTIES COMPILE_OPTIONS
                                                                                -Wno-double-promotion)
  set(parsers beatsim_fuzz_parsers)
elseif(TARGET beatsim_render)
  set(parsers beatsim::mesh beatsim::fem beatsim::vision beatsim::haptic beatsim::render)
else()
  # The sanitizer build has no VTK module: replay's reader is built here against VTK's I/O only.
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
  add_library(beatsim_fuzz_session_reader STATIC "${PROJECT_SOURCE_DIR}/render/session.cpp"
                                                 "${PROJECT_SOURCE_DIR}/render/vtk_io.cpp")
  target_include_directories(beatsim_fuzz_session_reader PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(beatsim_fuzz_session_reader PUBLIC beatsim::mesh PRIVATE ${VTK_LIBRARIES})
  beatsim_flags(beatsim_fuzz_session_reader)
  set(parsers beatsim::mesh beatsim::fem beatsim::vision beatsim::haptic beatsim_fuzz_session_reader)
endif()

list(TRANSFORM BEATSIM_FUZZ_TARGETS APPEND ".cpp" OUTPUT_VARIABLE fuzz_sources)
add_library(beatsim_fuzz_entries STATIC ${fuzz_sources} targets.cpp)
target_include_directories(beatsim_fuzz_entries PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_definitions(beatsim_fuzz_entries PUBLIC BEATSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(beatsim_fuzz_entries PUBLIC ${parsers})
beatsim_flags(beatsim_fuzz_entries)

if(BEATSIM_FUZZ)
  # Seeds go to the build tree at build time, never into the source tree.
  add_executable(beatsim_fuzz_seeds make_seeds.cpp)
  target_link_libraries(beatsim_fuzz_seeds PRIVATE beatsim_fuzz_entries)
  beatsim_flags(beatsim_fuzz_seeds)
  set(seeds_dir "${CMAKE_CURRENT_BINARY_DIR}/seeds")
  add_custom_command(OUTPUT "${seeds_dir}/.stamp"
                     COMMAND beatsim_fuzz_seeds "${PROJECT_SOURCE_DIR}" "${BEATSIM_DATA_DIR}" "${seeds_dir}"
                     COMMAND ${CMAKE_COMMAND} -E touch "${seeds_dir}/.stamp"
                     DEPENDS beatsim_fuzz_seeds "${PROJECT_SOURCE_DIR}/assets/scenes/membrane.yaml"
                             "${PROJECT_SOURCE_DIR}/assets/scenes/heart_patch.yaml"
                             "${PROJECT_SOURCE_DIR}/assets/rigs/default.yaml"
                     COMMENT "Writing the fuzz seed corpora")
  set(fuzz_exes)
  foreach(t ${BEATSIM_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz_main.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE BEATSIM_FUZZ_ENTRY=${t})
    target_link_libraries(fuzz_${t} PRIVATE beatsim_fuzz_entries)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    beatsim_flags(fuzz_${t})
    list(APPEND fuzz_exes fuzz_${t})
  endforeach()
  add_custom_target(beatsim_fuzz_targets ALL DEPENDS ${fuzz_exes} "${seeds_dir}/.stamp")
endif()

if(BEATSIM_BUILD_TESTS)
  beatsim_test(NAME fuzz_regression_tests LABEL unit SOURCES regression_test.cpp DEPS beatsim_fuzz_entries)
endif()
