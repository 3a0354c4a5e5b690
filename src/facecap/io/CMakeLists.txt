# The web pages' assets are bundled (esbuild, from npm) and embedded into the library, so that
# facecap writes self-contained pages wherever it runs.
set(web_dir ${PROJECT_SOURCE_DIR}/web)
set(viewer_bundle ${CMAKE_CURRENT_BINARY_DIR}/viewer.bundle.js)
add_custom_command(
  OUTPUT ${viewer_bundle}
  COMMAND ${web_dir}/node_modules/.bin/esbuild ${web_dir}/viewer/viewer.js --bundle --format=iife
          --minify --charset=ascii --log-level=warning --outfile=${viewer_bundle}
  DEPENDS ${web_dir}/viewer/viewer.js
  COMMENT "Bundling the 3-D viewer with three.js"
  VERBATIM)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
  COMMAND node ${web_dir}/tools/embed-assets.mjs ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
          kViewerHtml=${web_dir}/viewer/viewer.html kViewerScript=${viewer_bundle}
          kReportHtml=${web_dir}/report/report.html kReportScript=${web_dir}/report/report.js
  DEPENDS ${web_dir}/tools/embed-assets.mjs ${web_dir}/viewer/viewer.html ${viewer_bundle}
          ${web_dir}/report/report.html ${web_dir}/report/report.js
  COMMENT "Embedding the web pages"
  VERBATIM)

facecap_library(io SOURCES csv.cc frame_source.cc frame_sink.cc matroska_uids.cc take_folder.cc take_reader.cc
                frame_set_prefetcher.cc
                marker_trajectories.cc c3d.cc trc.cc animated_glb.cc base64.cc page_template.cc
                viewer_page.cc report_page.cc
                ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cc
                DEPS facecap_camera facecap_util ${OpenCV_LIBS} TinyGLTF::TinyGLTF
                     nlohmann_json::nlohmann_json Threads::Threads)
facecap_test(io csv_test)
facecap_test(io frame_io_test)
facecap_test(io take_reader_test)
facecap_test(io c3d_test)
facecap_test(io trc_test)
facecap_test(io animated_glb_test)
facecap_test(io base64_test)
facecap_test(io viewer_page_test USES_BROWSER)
facecap_test(io report_page_test USES_BROWSER)
