# Install rules and CPack DEB packages (docs/install.md is the layout's reference).
#
# One install COMPONENT per Debian package:
#   node       -> birdseye-node        (birdseye-node, its unit, the node env template)
#   aggregator -> birdseye-aggregator  (birdseye-aggregator, -log, -eval, -belief, -fleet, -keys, its unit and env;
#                                       -fleet talks only to the aggregator and is run where it runs, by cron)
#   viewer     -> birdseye-viewer      (birdseye-viewer)
#   tools      -> birdseye-tools       (birdseye-calib, -sim, -plan, -demo, the sim: source plugin)
# Every rule is guarded by if(TARGET ...) so that a build role without a program (a node-only
# configure) still installs and packages what it built. Packages are built by
# deploy/build-packages.sh (CMAKE_INSTALL_PREFIX=/usr); units name /usr/bin/... explicitly.
include(GNUInstallDirs)

set(BIRDSEYE_DEPLOY_DIR ${PROJECT_SOURCE_DIR}/deploy)
# Where a package ships what the systemd units and the admin's files live in: absolute paths,
# outside the install prefix on purpose (CPack's DEB generator keeps absolute destinations).
set(BIRDSEYE_UNIT_DIR /lib/systemd/system)
set(BIRDSEYE_ETC_DIR /etc/birdseye)

# birdseye_install_programs(COMPONENT NAME...): the programs that exist in this build role.
function(birdseye_install_programs component)
  foreach(program IN LISTS ARGN)
    if(TARGET ${program})
      install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${component})
    endif()
  endforeach()
endfunction()

birdseye_install_programs(node birdseye-node)
birdseye_install_programs(aggregator birdseye-aggregator birdseye-log birdseye-eval birdseye-belief birdseye-fleet birdseye-keys)
birdseye_install_programs(viewer birdseye-viewer)
birdseye_install_programs(tools birdseye-calib birdseye-sim birdseye-plan birdseye-demo)

# The sim: source plugin (part of the tools package): the node dlopens it from here.
if(TARGET birdseye-source-sim)
  install(TARGETS birdseye-source-sim LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/birdseye
    COMPONENT tools)
endif()

# The /etc/birdseye layout the units read, and where the rest goes (docs/install.md):
#   node:       /lib/systemd/system/birdseye-node@.service, /etc/birdseye/node.env.example
#               (conffile; copied by the admin to /etc/birdseye/node-<zone>.env),
#               /usr/share/doc/birdseye-node/examples/{node-zone1.env,field.yaml,zone1.yaml}
#   aggregator: /lib/systemd/system/birdseye-aggregator.service, /etc/birdseye/aggregator.env
#               (conffile), /usr/share/birdseye/proto/ (the wire schema, for clients in other
#               languages and for reading the MCAP recordings: one package only, since dpkg
#               refuses one path in two packages),
#               /usr/share/doc/birdseye-aggregator/examples/{aggregator.env,field.yaml,positions.csv}
#   both:       the empty /etc/birdseye/site/ for the site's field.yaml and zone files (the
#               admin's own, never shipped, so never touched by an upgrade).
# Conffiles are listed in deploy/debian/<package>/conffiles.
set(BIRDSEYE_EXAMPLES ${BIRDSEYE_DEPLOY_DIR}/examples)
if(TARGET birdseye-node)
  install(FILES ${BIRDSEYE_DEPLOY_DIR}/systemd/birdseye-node@.service
    DESTINATION ${BIRDSEYE_UNIT_DIR} COMPONENT node)
  install(FILES ${BIRDSEYE_EXAMPLES}/node-zone1.env DESTINATION ${BIRDSEYE_ETC_DIR}
    RENAME node.env.example COMPONENT node)
  install(DIRECTORY DESTINATION ${BIRDSEYE_ETC_DIR}/site COMPONENT node)
  install(FILES ${BIRDSEYE_EXAMPLES}/node-zone1.env ${BIRDSEYE_EXAMPLES}/field.yaml
    ${BIRDSEYE_EXAMPLES}/zone1.yaml
    DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/birdseye-node/examples COMPONENT node)
endif()
if(TARGET birdseye-aggregator)
  install(FILES ${BIRDSEYE_DEPLOY_DIR}/systemd/birdseye-aggregator.service
    DESTINATION ${BIRDSEYE_UNIT_DIR} COMPONENT aggregator)
  install(FILES ${BIRDSEYE_EXAMPLES}/aggregator.env DESTINATION ${BIRDSEYE_ETC_DIR}
    COMPONENT aggregator)
  install(DIRECTORY DESTINATION ${BIRDSEYE_ETC_DIR}/site COMPONENT aggregator)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/ DESTINATION ${CMAKE_INSTALL_DATADIR}/birdseye/proto
    COMPONENT aggregator FILES_MATCHING PATTERN "*.proto")
  install(FILES ${BIRDSEYE_EXAMPLES}/aggregator.env ${BIRDSEYE_EXAMPLES}/field.yaml
    ${BIRDSEYE_EXAMPLES}/positions.csv
    DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/birdseye-aggregator/examples COMPONENT aggregator)
endif()

# ---- CPack: one .deb per component, birdseye-<component>_<version>_<arch>.deb
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME birdseye)
# The package version: the project version, plus +git<commits>.<hash> from a git checkout, so
# every rebuilt commit upgrades the installed one (0.1.0+git212.ab12cd3 < 0.1.0+git213.ef45ab6 <
# 0.1.1). Read by deploy/build-packages.sh and the package test from the cache.
set(_deb_version ${PROJECT_VERSION})
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} rev-list --count HEAD
    OUTPUT_VARIABLE _commits OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _r1 ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} rev-parse --short=7 HEAD
    OUTPUT_VARIABLE _hash OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _r2 ERROR_QUIET)
  if(_r1 EQUAL 0 AND _r2 EQUAL 0 AND _commits AND _hash)
    set(_deb_version "${PROJECT_VERSION}+git${_commits}.${_hash}")
  endif()
endif()
set(BIRDSEYE_DEB_VERSION ${_deb_version} CACHE INTERNAL "the Debian package version")
set(CPACK_PACKAGE_VERSION ${BIRDSEYE_DEB_VERSION})
set(CPACK_PACKAGE_VENDOR birdseye)
set(CPACK_PACKAGE_CONTACT "birdseye maintainers <birdseye@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "overhead-camera ground truth for mobile robots")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Depends from dpkg-shlibdeps on the installed ELF files (for arm64, build-packages.sh points it
# at the sysroot through a wrapper on PATH).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The architecture of the binaries, not of the build machine (arm64 under the cross toolchain).
if(BIRDSEYE_DEB_ARCHITECTURE)
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${BIRDSEYE_DEB_ARCHITECTURE})
endif()
foreach(component node aggregator viewer tools)
  string(TOUPPER ${component} upper)
  set(CPACK_DEBIAN_${upper}_PACKAGE_NAME birdseye-${component})
endforeach()
set(CPACK_COMPONENT_NODE_DESCRIPTION "birdseye zone node: AprilTag detection on one overhead camera
 Runs on each Raspberry Pi (or PC) with a camera; sends tag detections and robot poses to the
 aggregator. Systemd unit birdseye-node@<zone>.service reads /etc/birdseye/node-<zone>.env.")
set(CPACK_COMPONENT_AGGREGATOR_DESCRIPTION "birdseye aggregator, log, eval and belief tools
 Fuses the zone nodes' detections into one world state, publishes it and records MCAP.
 Systemd unit birdseye-aggregator.service reads /etc/birdseye/aggregator.env.")
set(CPACK_COMPONENT_VIEWER_DESCRIPTION "birdseye viewer (Dear ImGui over GLFW/OpenGL)
 Shows a live aggregator, a node or a recorded MCAP file.")
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "birdseye calibration, simulation, planning and demo tools
 birdseye-calib, birdseye-sim, birdseye-plan, birdseye-demo and the sim: source plugin.")
# What a package needs besides its libraries: adduser for the postinst's system user; the
# GStreamer plugins a Pi camera (libcamera) or a USB camera (v4l2) is read through.
set(CPACK_DEBIAN_NODE_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_NODE_PACKAGE_RECOMMENDS
  "gstreamer1.0-libcamera, gstreamer1.0-plugins-base, gstreamer1.0-plugins-good")
set(CPACK_DEBIAN_AGGREGATOR_PACKAGE_DEPENDS "adduser")
# The tools' sim: plugin is built against the node's own classes, and the demo runs the node and
# the aggregator: the same build of both.
set(CPACK_DEBIAN_TOOLS_PACKAGE_DEPENDS
  "birdseye-node (= ${BIRDSEYE_DEB_VERSION}), birdseye-aggregator (= ${BIRDSEYE_DEB_VERSION})")
set(BIRDSEYE_DEBIAN_DIR ${BIRDSEYE_DEPLOY_DIR}/debian)
set(CPACK_DEBIAN_NODE_PACKAGE_CONTROL_EXTRA
  ${BIRDSEYE_DEBIAN_DIR}/node/conffiles ${BIRDSEYE_DEBIAN_DIR}/node/postinst
  ${BIRDSEYE_DEBIAN_DIR}/node/prerm ${BIRDSEYE_DEBIAN_DIR}/node/postrm)
set(CPACK_DEBIAN_AGGREGATOR_PACKAGE_CONTROL_EXTRA
  ${BIRDSEYE_DEBIAN_DIR}/aggregator/conffiles ${BIRDSEYE_DEBIAN_DIR}/aggregator/postinst
  ${BIRDSEYE_DEBIAN_DIR}/aggregator/prerm ${BIRDSEYE_DEBIAN_DIR}/aggregator/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# Only the components this build role installed anything for become packages.
include(CPack)
