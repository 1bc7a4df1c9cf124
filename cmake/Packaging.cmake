# SPDX-License-Identifier: Apache-2.0
# What `cmake --install` puts where, and the Debian package CPack makes of it
# (`cpack -G DEB` in a build directory; deploy/package_test.sh checks the result).
# The layout is the FHS one; the binary finds its data as ../share/staracc from its
# own directory (core/data_dir.hpp), so an unpacked or relocated tree works too.
include(GNUInstallDirs)

install(TARGETS staracc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/schema/missions/ DESTINATION ${CMAKE_INSTALL_DATADIR}/staracc/missions
        FILES_MATCHING PATTERN "*.json")
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# The system's own places: these stay absolute whatever the prefix (a Debian unit
# lives under /lib in bookworm, not /usr/lib).
install(FILES ${PROJECT_SOURCE_DIR}/deploy/staracc.service DESTINATION /lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/staracc.json DESTINATION /etc/staracc)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/debian/sysusers.conf DESTINATION /usr/lib/sysusers.d
        RENAME staracc.conf)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/debian/tmpfiles.conf DESTINATION /usr/lib/tmpfiles.d
        RENAME staracc.conf)

# Debian wants the copyright file and a compressed changelog in the package's docs.
set(changelog_gz ${CMAKE_BINARY_DIR}/changelog.gz)
add_custom_command(OUTPUT ${changelog_gz}
                   COMMAND gzip -9n -c ${PROJECT_SOURCE_DIR}/deploy/debian/changelog > ${changelog_gz}
                   DEPENDS ${PROJECT_SOURCE_DIR}/deploy/debian/changelog VERBATIM)
add_custom_target(staracc_changelog ALL DEPENDS ${changelog_gz})
install(FILES ${changelog_gz} ${PROJECT_SOURCE_DIR}/deploy/debian/copyright
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# staracc(1) from the help texts (deploy/make_manpage.sh; help2man from install-deps).
find_program(HELP2MAN help2man)
if(HELP2MAN)
  set(manpage ${CMAKE_BINARY_DIR}/staracc.1.gz)
  add_custom_command(OUTPUT ${manpage}
                     COMMAND ${PROJECT_SOURCE_DIR}/deploy/make_manpage.sh $<TARGET_FILE:staracc> ${manpage}
                     DEPENDS staracc ${PROJECT_SOURCE_DIR}/deploy/make_manpage.sh VERBATIM)
  add_custom_target(staracc_manpage ALL DEPENDS ${manpage})
  install(FILES ${manpage} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(STATUS "help2man not found: no staracc(1) in the package (deploy/install-deps.sh installs it)")
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME staracc)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "StarAcc maintainers <maintainers@users.noreply.staracc.example>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "StarAcc ingests a satellite's downlink (CCSDS frames from archive files\n\
and live TCP and UDP feeds), decodes its star tracker telemetry into a\n\
store, finds the orbits and measures each orbit's accuracy: noise\n\
equivalent angle, total error and the inter-boresight angle of the two\n\
units, with alerts and a JSON HTTP API.")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${PROJECT_SOURCE_DIR}/deploy/debian/postinst;${PROJECT_SOURCE_DIR}/deploy/debian/prerm;\
${PROJECT_SOURCE_DIR}/deploy/debian/postrm;${PROJECT_SOURCE_DIR}/deploy/debian/conffiles")
# adduser: postinst's user where systemd-sysusers is missing (prerm's
# deb-systemd-invoke is in init-system-helpers, which is essential).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
include(CPack)
