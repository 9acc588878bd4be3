# Writes generated/build_info.hpp (harness/build_info.hpp.in) with the commit the build is made from,
# run at every build (target hb_build_info), not only at configure time: an incremental build after a
# commit must not record the commit it was configured at. "-dirty": tracked files differ from HEAD.
# configure_file rewrites the header only when its text changes, so an unchanged commit rebuilds nothing.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC_DIR}
                OUTPUT_VARIABLE HB_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HB_GIT_COMMIT)
  set(HB_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC_DIR}
                  OUTPUT_VARIABLE _changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_changes)
    set(HB_GIT_COMMIT "${HB_GIT_COMMIT}-dirty")
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)
