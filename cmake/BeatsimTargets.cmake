# Helpers that give every project target the same flags, so module CMakeLists stay a few lines.

# beatsim_flags(target): C++20, warnings (as errors for project code), sanitizers when asked.
function(beatsim_flags target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
                                           -Wnull-dereference -Wdouble-promotion -Wformat=2)
  if(BEATSIM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(BEATSIM_SANITIZE)
    # GCC 12's flow analysis reports false maybe-uninitialized warnings in library templates
    # (OpenMesh, std::regex) once ASan instruments them; they stay warnings there, not errors.
    target_compile_options(${target} PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer
                                            -fno-sanitize-recover=undefined -Wno-error=maybe-uninitialized)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# beatsim_module(name SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# One folder, one library: beatsim::<name>. Public headers live next to the sources and are
# included as "<name>/<header>.hpp" from the repository root; files under <name>/detail/ are private.
function(beatsim_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_SOURCES)  # a module that is headers only so far
    add_library(beatsim_${name} INTERFACE)
    add_library(beatsim::${name} ALIAS beatsim_${name})
    target_include_directories(beatsim_${name} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(beatsim_${name} INTERFACE ${ARG_PUBLIC_DEPS})
    return()
  endif()
  add_library(beatsim_${name} ${ARG_SOURCES})
  add_library(beatsim::${name} ALIAS beatsim_${name})
  target_include_directories(beatsim_${name} PUBLIC "${PROJECT_SOURCE_DIR}")
  target_link_libraries(beatsim_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  beatsim_flags(beatsim_${name})
endfunction()
