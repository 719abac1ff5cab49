bodies_library(vision
  SOURCES
    contour_overlay.cc
    depth_contour.cc
    depth_normals.cc
    floor_plane.cc
    mesh_silhouette.cc
    organized_points.cc
    person_segmentation.cc
    region_gradient.cc
    static_background.cc
  DEPS bodies::core OpenCV::imgproc
  PRIVATE_DEPS OpenCV::imgcodecs)

# test_scenes.cc (analytic ray-cast depth scenes) is test and benchmark support, not library.
bodies_test(vision_test
  SOURCES
    test_scenes.cc
    depth_contour_test.cc
    depth_normals_test.cc
    floor_plane_test.cc
    mesh_silhouette_test.cc
    organized_points_test.cc
    person_segmentation_test.cc
  DEPS bodies::vision)

bodies_test(contour_overlay_test SOURCES contour_overlay_test.cc
  DEPS bodies::vision OpenCV::imgcodecs)
