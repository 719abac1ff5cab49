bodies_library(sim
  SOURCES
    clothing.cc
    fused_scan.cc
    kinect_noise.cc
    rasterizer.cc
    scene.cc
    bvh_retarget.cc
    motion.cc
    simulator.cc
    subject.cc
    tracker_sim.cc
  DEPS bodies::model bodies::measure bodies::io)

bodies_test(sim_test
  SOURCES
    clothing_test.cc
    kinect_noise_test.cc
    rasterizer_test.cc
    scene_test.cc
    simulator_test.cc
  DEPS bodies::sim)

bodies_test(sim_motion_test
  SOURCES
    bvh_retarget_test.cc
    motion_test.cc
    motion_test_model.cc
    tracker_sim_test.cc
  DEPS bodies::sim)
