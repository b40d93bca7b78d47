# cmake --install: the runtime headers, evade-codegen, and a package config so another project
# can find_package(evade) and call evade_add_policy() (docs/codegen.md).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(EVADE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/evade")
set_target_properties(evade_runtime PROPERTIES EXPORT_NAME runtime)
install(TARGETS evade_runtime evade-codegen EXPORT evadeTargets
        RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/runtime/include/" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(EXPORT evadeTargets NAMESPACE evade:: DESTINATION "${EVADE_INSTALL_CMAKEDIR}")

configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/evadeConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/evadeConfig.cmake"
                              INSTALL_DESTINATION "${EVADE_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/evadeConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/evadeConfig.cmake"
              "${PROJECT_BINARY_DIR}/evadeConfigVersion.cmake"
              "${PROJECT_SOURCE_DIR}/cmake/EvadePolicy.cmake"
        DESTINATION "${EVADE_INSTALL_CMAKEDIR}")
install(FILES "${PROJECT_SOURCE_DIR}/docs/arithmetic.md" "${PROJECT_SOURCE_DIR}/docs/codegen.md"
        DESTINATION "${CMAKE_INSTALL_DOCDIR}")
