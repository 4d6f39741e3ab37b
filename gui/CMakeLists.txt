# The optional Qt viewer (docs/architecture.md).
message(FATAL_ERROR "QUICKSAND_WITH_QT: the Qt viewer is not part of this version yet; "
  "configure without this option.")
