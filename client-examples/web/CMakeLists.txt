# The web viewer: its scripts bundled with three.js (from the npm registry, pinned by
# package-lock.json) by esbuild into ${CMAKE_BINARY_DIR}/web, which striderd serves at / with
# --web-root, and which installs as share/strider/web, striderd's default web root.
include(GNUInstallDirs)
find_program(NPM npm REQUIRED)
set(viewer_dir ${CMAKE_BINARY_DIR}/web)
set(viewer_scripts src/viewer.js src/connection.js src/skeleton.js src/figure.js src/trail.js src/controls.js)
set(viewer_pages index.html style.css)
set(npm_stamp ${CMAKE_CURRENT_BINARY_DIR}/node_modules/.package-lock.json)

add_custom_command(OUTPUT ${npm_stamp}
  COMMAND ${CMAKE_COMMAND} -E copy package.json package-lock.json ${CMAKE_CURRENT_BINARY_DIR}
  COMMAND ${NPM} ci --prefix ${CMAKE_CURRENT_BINARY_DIR} --no-audit --no-fund --loglevel=error
  DEPENDS package.json package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "npm ci: three.js and esbuild for the web viewer")

add_custom_command(OUTPUT ${viewer_dir}/viewer.js ${viewer_dir}/index.html ${viewer_dir}/style.css
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${CMAKE_CURRENT_BINARY_DIR}/node_modules
          ${CMAKE_CURRENT_BINARY_DIR}/node_modules/.bin/esbuild src/viewer.js --bundle --format=esm --minify
          --sourcemap --target=es2020 --log-level=warning --outfile=${viewer_dir}/viewer.js
  COMMAND ${CMAKE_COMMAND} -E copy ${viewer_pages} ${viewer_dir}
  DEPENDS ${npm_stamp} ${viewer_scripts} ${viewer_pages}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "esbuild: the web viewer into ${viewer_dir}")
add_custom_target(strider_viewer ALL DEPENDS ${viewer_dir}/viewer.js)

install(DIRECTORY ${viewer_dir}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/strider/web)
