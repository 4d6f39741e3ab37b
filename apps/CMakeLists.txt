# The `quicksand` command wires the parts together.
add_executable(quicksand quicksand.cpp)
target_link_libraries(quicksand PRIVATE quicksand_engine CLI11::CLI11 quicksand_warnings)
install(TARGETS quicksand)
