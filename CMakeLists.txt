cmake_minimum_required(VERSION 3.16)
project(pcc_lab C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# The default build is portable (baseline x86-64): the engine picks its SIMD backend at run time
# (simulation.backend). PCC_NATIVE=ON also tunes the rest of the code for the build machine.
option(PCC_NATIVE "also optimise the non-engine code for the build machine (-march=native)" OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(PCC_NATIVE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=native>)
endif()
# no fused multiply-add by contraction: every backend (and build) does the same IEEE arithmetic
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)
# sqrt without errno: lets the force loops vectorise (results stay IEEE; no -ffast-math)
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno>)
# __FILE__ (log locations, assertions) relative to the source tree: no source path in the binaries
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=>)

find_package(catkin REQUIRED COMPONENTS roscpp std_msgs std_srvs geometry_msgs visualization_msgs tf2_msgs rosgraph_msgs
  actionlib actionlib_msgs diagnostic_updater diagnostic_msgs dynamic_reconfigure message_generation)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenSSL REQUIRED)  # SHA-256 content digests of checkpoints (libssl-dev)

# the shared Python of nodes, scripts and tests (src/pcc_lab, setup.py); before generate_messages
catkin_python_setup()

add_message_files(FILES StressStrain.msg CrackEvent.msg CrackEventArray.msg CrackCounts.msg LabStatus.msg Porosity.msg TestSummary.msg CreepSample.msg
  TestInfo.msg CampaignProgress.msg PorosityFit.msg Protocol.msg)
add_service_files(FILES GenerateSample.srv CreateFlaws.srv Corrode.srv SetConfinement.srv StartLoading.srv
  GetSummary.srv SampleFile.srv MeasurePorosity.srv SetTestType.srv CreepTest.srv)
# the long phases as actions (issue 31): genesis, corrosion, a loading test, a creep test
add_action_files(FILES GenerateSample.action Corrode.action RunTest.action CreepTest.action)
generate_messages(DEPENDENCIES std_msgs actionlib_msgs)
# the visualisation parameters of pcc_sim_node, reconfigurable while it runs (issue 31)
generate_dynamic_reconfigure_options(cfg/Visualisation.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES pcc_core
  CATKIN_DEPENDS message_runtime roscpp std_msgs std_srvs geometry_msgs visualization_msgs actionlib_msgs
)
# rostest's Python nodes need the generated messages importable at configure time (ros-on-debian pitfall 3)
file(MAKE_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_PYTHON_DESTINATION} ${CATKIN_DEVEL_PREFIX}/lib)

# ---------------------------------------------------------------- ROS-free core library (all physics)
add_library(pcc_core
  # layers, lowest first: an include only points down (test/check_layers.py)
  src/core/base/config.cpp
  src/core/base/schema.cpp
  src/core/base/paths.cpp
  src/core/base/version.cpp
  src/core/base/progress.cpp
  src/core/engine/model.cpp
  src/core/engine/neighbor.cpp
  src/core/engine/simulation.cpp
  src/core/engine/servo.cpp
  src/core/engine/fix.cpp
  src/core/engine/backend_scalar.cpp
  src/core/pcc/corrosion.cpp
  src/core/pcc/transport.cpp
  src/core/pcc/front.cpp
  src/core/pcc/nmr.cpp
  src/core/pcc/probe.cpp
  src/core/lab/genesis.cpp
  src/core/lab/biaxial.cpp
  src/core/lab/flaws.cpp
  src/core/lab/specimen.cpp
  src/core/lab/envelope.cpp
  src/core/lab/creep.cpp
  src/core/lab/crack_analysis.cpp
  src/core/lab/summary.cpp
  src/core/io/digest.cpp
  src/core/io/hdf5_io.cpp
  src/core/jobs/lab.cpp
  src/core/jobs/app.cpp
  src/core/jobs/calibrate.cpp
  src/core/jobs/campaign.cpp
  src/core/jobs/characterisation.cpp
  src/core/jobs/creep_job.cpp
  src/core/jobs/slurm.cpp
  src/core/jobs/bench.cpp
)
# engine backends: one translation unit per instruction set, compiled with its target flags
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  target_sources(pcc_core PRIVATE src/core/engine/backend_avx2.cpp src/core/engine/backend_avx512.cpp)
  set_source_files_properties(src/core/engine/backend_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(src/core/engine/backend_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512vl;-mavx512bw;-mavx512dq;-mbmi2")
  target_compile_definitions(pcc_core PRIVATE PCC_X86_BACKENDS=1)
endif()
target_include_directories(pcc_core PUBLIC include)
target_include_directories(pcc_core PRIVATE ${HDF5_INCLUDE_DIRS})  # no public header includes hdf5.h
# provenance: one version source (package.xml), and the git commit of every build (cmake/git_commit.cmake
# runs at each build and rewrites git_commit.hpp only when the commit changes)
file(READ ${PROJECT_SOURCE_DIR}/package.xml PCC_PACKAGE_XML)
string(REGEX MATCH "<version>([^<]+)</version>" _ "${PCC_PACKAGE_XML}")
set(PCC_LAB_VERSION "${CMAKE_MATCH_1}")
add_custom_target(pcc_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.hpp
  COMMENT "recording the git commit of the build")
add_dependencies(pcc_core pcc_git_commit)
# the folder is made by the pcc_git_commit target at build time (catkin_lint cannot see that)
#catkin_lint: ignore_once missing_directory
target_include_directories(pcc_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
set_source_files_properties(src/core/base/version.cpp PROPERTIES COMPILE_DEFINITIONS "PCC_LAB_VERSION=\"${PCC_LAB_VERSION}\"")
target_link_libraries(pcc_core PUBLIC OpenMP::OpenMP_CXX yaml-cpp ${HDF5_C_LIBRARIES} nlohmann_json::nlohmann_json Eigen3::Eigen OpenSSL::Crypto)
# no source path is compiled in: the core finds config/ and data/ at run time beside libpcc_core.so
# (pcc::share_dir, base/paths.hpp): <prefix>/share/pcc_lab of the install space, or of the devel space,
# where these links point at the source tree
target_link_libraries(pcc_core PRIVATE ${CMAKE_DL_LIBS})
file(MAKE_DIRECTORY ${CATKIN_DEVEL_PREFIX}/share/pcc_lab)
foreach(d config data)  # not launch/ or scripts/: roslaunch and rosrun would find those twice
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${d} ${CATKIN_DEVEL_PREFIX}/share/pcc_lab/${d} SYMBOLIC)
endforeach()
set_target_properties(pcc_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---------------------------------------------------------------- CLI
add_executable(pcc_lab_cli src/cli/main.cpp)
target_link_libraries(pcc_lab_cli pcc_core)
set_target_properties(pcc_lab_cli PROPERTIES OUTPUT_NAME pcc_lab
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# ---------------------------------------------------------------- ROS nodes (thin wrappers)
# wildcard binds become loopback binds unless the lab is told to listen elsewhere (src/ros/loopback_bind.cpp);
# pcc_sim_node links it ahead of libc, other processes get it by LD_PRELOAD (scripts/loopback)
add_library(pcc_loopback SHARED src/ros/loopback_bind.cpp)
add_executable(pcc_sim_node src/ros/sim_node.cpp src/ros/lab_msgs.cpp)
target_include_directories(pcc_sim_node PRIVATE ${catkin_INCLUDE_DIRS})
# the generated dynamic_reconfigure header names itself by __FILE__: no build or source path in the binary
target_compile_options(pcc_sim_node PRIVATE -fmacro-prefix-map=${CATKIN_DEVEL_PREFIX}/=
                       -fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
target_link_libraries(pcc_sim_node -Wl,--no-as-needed pcc_loopback -Wl,--as-needed pcc_core ${catkin_LIBRARIES})
add_dependencies(pcc_sim_node ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
catkin_install_python(PROGRAMS nodes/bag_recorder.py nodes/characterisation_node.py nodes/data_logger_node.py nodes/load_frame_node.py
  nodes/nmr_probe_node.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS pcc_sim_node DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS pcc_core pcc_loopback pcc_lab_cli
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
# everything a launch or a node needs at run time; scripts/ (plot_result.py, run_test, loopback, ...) keep
# their permissions, and rosrun finds them in the share folder
install(DIRECTORY config launch data rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY scripts DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} USE_SOURCE_PERMISSIONS)

# ---------------------------------------------------------------- tests (CTest; README's test command)
if(CATKIN_ENABLE_TESTING OR BUILD_TESTING)
  enable_testing()
  find_package(GTest REQUIRED)
  set(PCC_CLI $<TARGET_FILE:pcc_lab_cli>)
  foreach(t config contact_law engine genesis biaxial io corrosion nmr probe calibrate flaws lab specimen transport front creep slurm)
    add_executable(test_${t} test/test_${t}.cpp)
    target_link_libraries(test_${t} pcc_core GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${t} PRIVATE PCC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_include_directories(test_${t} PRIVATE ${HDF5_INCLUDE_DIRS})  # test_io reads files with the C API
    add_test(NAME unit_${t} COMMAND test_${t})
  endforeach()
  # the ROS messages carry every record field by name (src/ros/record_msg.hpp)
  add_executable(test_lab_msgs test/test_lab_msgs.cpp src/ros/lab_msgs.cpp)
  target_include_directories(test_lab_msgs PRIVATE ${catkin_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/src/ros)
  target_link_libraries(test_lab_msgs pcc_core ${catkin_LIBRARIES} GTest::gtest GTest::gtest_main)
  add_dependencies(test_lab_msgs ${PROJECT_NAME}_generate_messages_cpp)
  add_test(NAME unit_lab_msgs COMMAND test_lab_msgs)
  set_tests_properties(unit_biaxial PROPERTIES LABELS "regression")
  # the quasi-static check runs as its own (slower) test
  set_tests_properties(unit_biaxial PROPERTIES ENVIRONMENT "GTEST_FILTER=-BiaxialSlow.*")
  add_test(NAME slow_quasi_static COMMAND test_biaxial --gtest_filter=BiaxialSlow.*)
  set_tests_properties(slow_quasi_static PROPERTIES LABELS "slow")
  # genesis quality over seeds 1-20 at the default resolution (about 4 min on 2 cores)
  set_tests_properties(unit_genesis PROPERTIES ENVIRONMENT "GTEST_FILTER=-GenesisSeeds*:GenesisZoo.*")
  add_test(NAME genesis_seeds COMMAND test_genesis --gtest_filter=GenesisSeeds.*)
  set_tests_properties(genesis_seeds PROPERTIES LABELS "regression" TIMEOUT 900)
  # the material zoo (config/materials), seeds 1-10 each at about 4 000 disks (about 1.5 min on 2 cores)
  add_test(NAME genesis_zoo COMMAND test_genesis --gtest_filter=GenesisZoo.*)
  set_tests_properties(genesis_zoo PROPERTIES LABELS "regression" TIMEOUT 900)
  # seeds 1-5 at 0.15 mm (about 33 000 disks each, several minutes): label heavy, outside the default run
  # (scripts/run_tests.sh runs it with: bash scripts/run_tests.sh -L heavy)
  add_test(NAME genesis_seeds_r015 COMMAND test_genesis --gtest_filter=GenesisSeedsR015.*)
  set_tests_properties(genesis_seeds_r015 PROPERTIES LABELS "heavy" TIMEOUT 1800)
  # issue 30: about 1 200 hostile inputs and faults (CLI and config, files, ROS calls, launch args, faults,
  # load), each classified; the table of counts goes to the test's output (about 2.5 min: label heavy)
  add_test(NAME hostile_inputs COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/run_with_ros.sh ${CMAKE_BINARY_DIR}
           /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/hostile_inputs.py ${CMAKE_BINARY_DIR})
  set_tests_properties(hostile_inputs PROPERTIES LABELS "heavy" TIMEOUT 900)
  add_test(NAME cli COMMAND bash ${PROJECT_SOURCE_DIR}/test/test_cli.sh ${PCC_CLI} ${PROJECT_SOURCE_DIR})
  add_test(NAME plot_result COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_plot_result.py)
  add_test(NAME python_logfile COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_logfile.py)
  # ---- ROS integration tests (rostest), each through test/ros/run_rostest.sh (sources devel/setup.bash)
  # ROSTESTS-BEGIN
  # test/ros/<name>.test + <name>.py (rostest), small sample (~750 disks), one thread each; label "ros"
  foreach(t lab_cli_equality logger_hdf5 bad_service_calls logger_sigkill rosbag_replay markers nmr_probe responsive_lab
            two_labs test_types characterisation_pipeline time_processes frames actions diagnostics)
    add_test(NAME rostest_${t} COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/run_rostest.sh ${t} ${CMAKE_BINARY_DIR})
    set_tests_properties(rostest_${t} PROPERTIES LABELS ros TIMEOUT 300)
  endforeach()
  # the Table 7 campaign through the virtual lab (scripts/run_campaign.py --matrix table7, two roslaunch cases)
  add_test(NAME ros_campaign_table7 COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/run_with_ros.sh ${CMAKE_BINARY_DIR}
           /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/ros/campaign_table7.py ${PCC_CLI})
  set_tests_properties(ros_campaign_table7 PROPERTIES LABELS ros TIMEOUT 600)
  # a pool of two labs (launch/lab_pool.launch) and the dispatcher (run_campaign.py --pool): a killed lab's case
  # is requeued, a restarted dispatcher runs only the cases left, results equal pcc_lab biaxial bit for bit
  add_test(NAME ros_lab_pool COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/run_with_ros.sh ${CMAKE_BINARY_DIR}
           /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/ros/lab_pool.py ${PCC_CLI})
  set_tests_properties(ros_lab_pool PROPERTIES LABELS ros TIMEOUT 600)
  # ROSTESTS-END
  # no launch argument reaches a shell: the recorder with a hostile output_dir (command injection)
  add_test(NAME ros_recorder_injection COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/run_with_ros.sh ${CMAKE_BINARY_DIR}
           /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/ros/recorder_injection.py)
  set_tests_properties(ros_recorder_injection PROPERTIES LABELS ros TIMEOUT 600)
  # the package installed (DESTDIR into a temporary folder) runs a test from the install space alone
  add_test(NAME install_space COMMAND bash ${PROJECT_SOURCE_DIR}/test/install_space.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(install_space PROPERTIES LABELS ros TIMEOUT 300)
  # roslaunch --ros-args lists no required or internal argument; rosservice's YAML number formats (issue 31)
  add_test(NAME ros_launch_ergonomics COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/launch_ergonomics.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(ros_launch_ergonomics PROPERTIES LABELS ros TIMEOUT 120)
  # scripts/bag_to_csv: flat CSVs from a recorded test, the peak and crack count equal to the summary's (issue 31)
  add_test(NAME ros_bag_to_csv COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/bag_to_csv.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(ros_bag_to_csv PROPERTIES LABELS ros TIMEOUT 300)
  # scripts/run_test: the test's exit status through roslaunch, bad arguments refused before genesis
  add_test(NAME ros_run_test_exit COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/run_test_exit.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(ros_run_test_exit PROPERTIES LABELS ros TIMEOUT 300)
  # the lab listens on loopback unless told otherwise (libpcc_loopback.so, scripts/loopback; ss -ltnp)
  add_test(NAME ros_loopback_lab COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/loopback_lab.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(ros_loopback_lab PROPERTIES LABELS ros TIMEOUT 300)
  # the lab in a private network namespace (scripts/isolated.sh): unreachable from other machines
  add_test(NAME ros_isolated_lab COMMAND bash ${PROJECT_SOURCE_DIR}/test/ros/isolated_lab.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(ros_isolated_lab PROPERTIES LABELS ros TIMEOUT 300)
  add_test(NAME paper_figures COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_paper_figures.py ${PCC_CLI})
  add_test(NAME table8_figures COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_table8_figures.py ${PCC_CLI})
  # a one-node Slurm cluster on localhost (slurm-wlm, munge): the campaign's job array equals the local run
  add_test(NAME slurm_campaign COMMAND bash ${PROJECT_SOURCE_DIR}/test/slurm_campaign.sh ${PCC_CLI})
  set_tests_properties(slurm_campaign PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  # the HDF5 readers under valgrind on tampered files: 0 invalid reads (issue 30)
  add_test(NAME readers_valgrind COMMAND bash ${PROJECT_SOURCE_DIR}/test/readers_valgrind.sh ${PCC_CLI})
  set_tests_properties(readers_valgrind PROPERTIES LABELS valgrind TIMEOUT 600 SKIP_RETURN_CODE 77)
  add_test(NAME characterisation COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/test_characterisation.py ${PCC_CLI})
  # every path the README and docs/ name exists; none points outside the repository
  add_test(NAME doc_paths COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/check_doc_paths.py ${PROJECT_SOURCE_DIR})
  add_test(NAME layers COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/check_layers.py ${PROJECT_SOURCE_DIR})
  # every import and tool of the Python nodes and scripts is declared in package.xml (issue 31)
  add_test(NAME package_deps COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/check_package_deps.py ${PROJECT_SOURCE_DIR})
endif()
