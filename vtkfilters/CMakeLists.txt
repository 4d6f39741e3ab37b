# The VTK analysis module and its ParaView plugin (docs/architecture.md, "Build routes").
message(FATAL_ERROR "QUICKSAND_WITH_VTK / QUICKSAND_WITH_PARAVIEW: the VTK filters and the ParaView "
  "plugin are not part of this version yet; configure without these options.")
