# Writes OUT (the version header) from core/util/version.h.in: the project version VERSION and
# `git describe --always --dirty` of SOURCE_DIR ("" when SOURCE_DIR is not a git checkout, e.g. a
# source tarball, or git is missing). Run at configure time and by the birdseye_version target on
# every build; configure_file leaves OUT untouched when its text is unchanged, so only a new
# commit or a change of dirtiness recompiles version.cc.
#   cmake -DSOURCE_DIR=... -DVERSION=0.1.0 -DOUT=.../birdseye_version.h -P version.cmake
set(BIRDSEYE_PROJECT_VERSION "${VERSION}")
set(BIRDSEYE_GIT_DESCRIBE "")
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty
                  WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE status OUTPUT_VARIABLE describe
                  ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(status EQUAL 0)
    set(BIRDSEYE_GIT_DESCRIBE "${describe}")
  endif()
endif()
configure_file("${CMAKE_CURRENT_LIST_DIR}/version.h.in" "${OUT}" @ONLY)
