# `cmake --install build --prefix PREFIX` (docs/install.md): the `sacrwb` command, the layers'
# static libraries with their headers and a CMake package (find_package(sacrwb): targets
# sacrwb::core, sacrwb::sim, ...), the Python module, and the shipped models, configs and docs.
# The same rules make the Debian package (cmake/package.cmake).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Every layer a program of one's own may link; report because experiment links it.
set(SACRWB_INSTALLED_LAYERS core sim env sumo report control nn agents experiment)
set(installed_targets)
foreach(layer IN LISTS SACRWB_INSTALLED_LAYERS)
  set_target_properties(sacrwb_${layer} PROPERTIES EXPORT_NAME ${layer})
  list(APPEND installed_targets sacrwb_${layer})
endforeach()

install(TARGETS sacrwb RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${installed_targets} EXPORT sacrwbTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/sacrwb DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/src/generated/sacrwb/core/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sacrwb/core)

set(SACRWB_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sacrwb)
install(EXPORT sacrwbTargets NAMESPACE sacrwb:: DESTINATION ${SACRWB_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sacrwbConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/sacrwbConfig.cmake
                              INSTALL_DESTINATION ${SACRWB_CMAKE_INSTALL_DIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sacrwbConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sacrwbConfig.cmake
              ${PROJECT_BINARY_DIR}/sacrwbConfigVersion.cmake
        DESTINATION ${SACRWB_CMAKE_INSTALL_DIR})

# The data folder the installed binaries search (include/sacrwb/core/data_path.h).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/configs
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sacrwb)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE
              ${PROJECT_SOURCE_DIR}/cmake/debian/copyright
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The manual page and the changelog, gzipped as Debian keeps them (-n: no name or time stamp).
string(TIMESTAMP SACRWB_PACKAGE_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
configure_file(${PROJECT_SOURCE_DIR}/cmake/debian/changelog.in ${PROJECT_BINARY_DIR}/changelog
               @ONLY)
foreach(page IN ITEMS ${PROJECT_BINARY_DIR}/changelog ${PROJECT_SOURCE_DIR}/cmake/debian/sacrwb.1)
  get_filename_component(name ${page} NAME)
  execute_process(COMMAND gzip -9nc ${page} OUTPUT_FILE ${PROJECT_BINARY_DIR}/${name}.gz
                  COMMAND_ERROR_IS_FATAL ANY)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/changelog.gz DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_BINARY_DIR}/sacrwb.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
        FILES_MATCHING PATTERN "*.md")

if(SACRWB_PYTHON)
  # Debian's layout: PREFIX/lib/python3/dist-packages is on /usr/bin/python3's path for /usr
  # (and /usr/local as lib/python3.X/dist-packages; another prefix goes on PYTHONPATH).
  set(SACRWB_PYTHON_INSTALL_DIR lib/python3/dist-packages
      CACHE STRING "Where `cmake --install` puts the Python module, relative to the prefix")
  install(TARGETS sacrwb_python LIBRARY DESTINATION ${SACRWB_PYTHON_INSTALL_DIR})
  install(FILES ${PROJECT_SOURCE_DIR}/python/sacrwb_numpy.py
          DESTINATION ${SACRWB_PYTHON_INSTALL_DIR})
endif()
