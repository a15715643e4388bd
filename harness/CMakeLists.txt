# harness/: what puts the parts together, one sub-folder per target (docs/architecture.md).
add_subdirectory(station)
add_subdirectory(report)
add_subdirectory(run)
add_subdirectory(panel)
add_subdirectory(cli/terminal)
add_subdirectory(cli)
