# The CalculiX reference: mesh and deck writer, .dat reader, the thin-plate closed form (runs ccx,
# skips loudly without it), the command's bad input, the re-solve of a shipped deck.
beatsim_test(NAME reference_unit_tests LABEL unit
  SOURCES mesh_deck_test.cpp closed_form_test.cpp
  DEPS beatsim::reference)
beatsim_test(NAME reference_integration_tests LABEL integration
  SOURCES shipped_test.cpp cli_test.cpp
  DEPS beatsim::reference)
