# The browser viewer: index.html, viewer.js (with its modules ground.js and view_link.js) and
# viewer.css, plus the parts of three.js and 3d-tiles-renderer they import
# (web/vendor_files.txt), copied from web/node_modules into one
# directory that `patchwork serve --web-root` serves and `patchwork export --format 3dtiles`
# copies next to a tileset. Nothing is compiled or bundled: index.html's import map points at
# vendor/<package>/<path>, the same paths as under node_modules.
#
# Sets PATCHWORK_WEB_DIR in the parent scope: that directory, or empty when web/node_modules is
# missing (the build then has no viewer, and says so once at configure time).
#
# The copy goes to ${CMAKE_BINARY_DIR}/web-root rather than to this directory's own binary dir
# (${CMAKE_BINARY_DIR}/web), which also holds CMakeFiles/ and cmake_install.cmake: everything in
# the served directory is public and is copied into exports.

set(web_root "${CMAKE_BINARY_DIR}/web-root")
set(node_modules "${CMAKE_CURRENT_SOURCE_DIR}/node_modules")

set(viewer_files index.html viewer.js viewer.css ground.js view_link.js)

# The vendor list: one path a line, '#' starts a comment line.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/vendor_files.txt" vendor_lines)
set(vendor_files "")
foreach(line IN LISTS vendor_lines)
  string(STRIP "${line}" line)
  if(line AND NOT line MATCHES "^#")
    list(APPEND vendor_files "${line}")
  endif()
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/vendor_files.txt")

set(missing "")
foreach(file IN LISTS vendor_files)
  if(NOT EXISTS "${node_modules}/${file}")
    list(APPEND missing "${file}")
  endif()
endforeach()

if(missing)
  list(JOIN missing "\n    " missing_lines)
  if(EXISTS "${node_modules}")
    # node_modules is there but holds other versions than package-lock.json pins.
    set(reason "web/node_modules lacks files the viewer imports (another version installed?):\n    ${missing_lines}\n  run `npm ci --prefix web` to install the versions in web/package-lock.json")
  else()
    set(reason "web/node_modules is missing: run scripts/setup.sh (npm ci --prefix web)")
  endif()
  message(WARNING "patchwork_web: ${reason}. The browser viewer is left out of this build "
                  "(patchwork serve and export --format 3dtiles work without it).")
  # Configure again by itself once `npm ci` has created node_modules: the new directory
  # changes web/'s modification time.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}")
  # Building the target by name fails with the same advice instead of doing nothing quietly.
  add_custom_target(patchwork_web
    COMMAND "${CMAKE_COMMAND}" -E echo "patchwork_web: ${reason}"
    COMMAND "${CMAKE_COMMAND}" -E false
    VERBATIM)
  set(PATCHWORK_WEB_DIR "" PARENT_SCOPE)
  return()
endif()

# A later `npm ci` (another pinned version) re-runs the configure step and thus this check.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json" "${node_modules}/.package-lock.json")

# One copy rule per file: a changed viewer.js is copied again on the next build, nothing else.
set(copied "")
foreach(file IN LISTS viewer_files)
  add_custom_command(
    OUTPUT "${web_root}/${file}"
    COMMAND "${CMAKE_COMMAND}" -E copy "${CMAKE_CURRENT_SOURCE_DIR}/${file}" "${web_root}/${file}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${file}"
    COMMENT "web viewer: ${file}"
    VERBATIM)
  list(APPEND copied "${web_root}/${file}")
endforeach()
foreach(file IN LISTS vendor_files)
  add_custom_command(
    OUTPUT "${web_root}/vendor/${file}"
    COMMAND "${CMAKE_COMMAND}" -E copy "${node_modules}/${file}" "${web_root}/vendor/${file}"
    DEPENDS "${node_modules}/${file}"
    COMMENT "web viewer: vendor/${file}"
    VERBATIM)
  list(APPEND copied "${web_root}/vendor/${file}")
endforeach()

add_custom_target(patchwork_web ALL DEPENDS ${copied})

set(PATCHWORK_WEB_DIR "${web_root}" PARENT_SCOPE)
