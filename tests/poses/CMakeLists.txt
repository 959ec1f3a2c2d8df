mannequin_add_test(poses_test SOURCES pose_library_test.cpp LIBS mannequin::poses)
