# SPDX-License-Identifier: BSD-3-Clause
# tests/: GoogleTest suites mirroring the source tree, plus a consumer of the installed package.
find_package(GTest REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Multiprecision: exact references for the predicates
include(GoogleTest)

# bitemesh_test(<name> <source>...): one test executable, its cases registered with CTest.
function(bitemesh_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE bitemesh::bitemesh GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  bitemesh_warnings(${name})
  # every case has a time limit, generous but finite: a deadlock fails instead of hanging CI
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# core/: tests/core/<folder>/<name>_test.cpp, mirroring core/src, is the executable core_<name>_test.
set(core_tests
  error generate curves_pipeline flat_map vertex_target
  algebra/metric algebra/metric_distance algebra/predicates algebra/ellipse algebra/exact_sum
  domain/domain domain/lfs domain/boundary_curves
  fields/metric_field fields/metric_presets fields/background_field fields/control_spacing fields/control_spacing_steps
  fields/hessian_field fields/transfer
  biting/biter biting/candidate_queue biting/edge_collapse
  triangulation/triangulation triangulation/cdt triangulation/metric_flips triangulation/smoothing
  quality/quality
  io/poly_io io/medit_io io/writers)
foreach(test IN LISTS core_tests)
  get_filename_component(name ${test} NAME)
  bitemesh_test(core_${name}_test core/${test}_test.cpp)
endforeach()
# These include core/'s private headers: the spacing's steps, the biter's candidate queue (held
# against a binary heap), the flat map.
foreach(name control_spacing_steps candidate_queue flat_map)
  target_include_directories(core_${name}_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
endforeach()
foreach(name medit_io writers generate)  # they read the files of tests/data
  target_compile_definitions(core_${name}_test PRIVATE BITEMESH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endforeach()
bitemesh_test(index_box_tree_test index/box_tree_test.cpp)
bitemesh_test(parallel_test parallel/parallel_test.cpp)
find_package(TBB REQUIRED)
target_link_libraries(parallel_test PRIVATE TBB::tbb)  # tbb::global_control in the determinism test
# The MPI driver's logic with threads for processes: it includes parallel/'s private transport header.
bitemesh_test(parallel_distributed_test parallel/distributed_test.cpp)
target_include_directories(parallel_distributed_test PRIVATE ${PROJECT_SOURCE_DIR}/parallel/src)
target_link_libraries(core_predicates_test PRIVATE Boost::headers)

# The command line's main job and its errors, end to end.
if(BITEMESH_BUILD_TOOLS)
  # cli_expect(<name> <exit code> <regex> <args>...): the exact exit code of issue 6, and the output.
  # Every command-line test checks both: a test on the output alone passes on a crash that printed
  # it, and WILL_FAIL accepts any non-zero code (exit 4, an internal error, included).
  # cli_expect_without(<name> <regex> <forbidden regex> <args>...): exit 0, and no match of the second.
  set(out ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
  file(MAKE_DIRECTORY ${out} ${out}/dir.msh)
  function(cli_expect name code regex)
    string(REPLACE ";" "|" cmd "$<TARGET_FILE:bitemesh_cli>;${ARGN}")
    add_test(NAME cli_${name}
      COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" -DCODE=${code} "-DREGEX=${regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.cmake)
  endfunction()
  function(cli_expect_without name regex forbidden)
    string(REPLACE ";" "|" cmd "$<TARGET_FILE:bitemesh_cli>;${ARGN}")
    add_test(NAME cli_${name}
      COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" -DCODE=0 "-DREGEX=${regex}" "-DFORBIDDEN=${forbidden}"
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.cmake)
  endfunction()
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  cli_expect(demo_runs 0 "M1 \\(\\+\\) M2" demo)
  cli_expect(demo_bad_metric 2 "radii must be finite and positive" demo --m1 1,-2,0)
  cli_expect(unknown_command 1 "unknown command 'frobnicate'" frobnicate)

  # bitemesh spacing: a good file, then bad input that must fail with a message naming file and line.
  # The parallel path: parts bitten concurrently and stitched; the report lists them.
  # The MPI driver under mpirun: the same file as one process, byte for byte.
  if(TARGET bitemesh_mpi AND MPIEXEC_EXECUTABLE)
    add_test(NAME mpi_same_mesh_as_one_process
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parallel/mpi_test.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:bitemesh_cli>
                     $<TARGET_FILE:bitemesh_mpi> ${CMAKE_CURRENT_BINARY_DIR}/mpi_out)
    # --target-vertices needs the count on every rank; only rank 0 has the mesh: refused, not a hang.
    add_test(NAME mpi_target_vertices_refused COMMAND ${CMAKE_COMMAND}
             "-DCMD=$<TARGET_FILE:bitemesh_mpi>|mesh|square|--size|0.05|--target-vertices|500" -DCODE=2
             "-DREGEX=--target-vertices: not supported by bitemesh-mpi" -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.cmake)
  endif()
  # The --report JSON: valid, with the counts of the mesh written beside it.
  add_test(NAME cli_report_json COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_json.py $<TARGET_FILE:bitemesh_cli>
                                        ${CMAKE_CURRENT_BINARY_DIR}/report_json)
  # The conformity suite of issue 22: eleven cases in the mmg2d form on backgrounds of their own,
  # judged against the analytic metric (docs/conformity.md). Debian's python3, whose NumPy
  # tools/bootstrap installs (the python3 first on PATH may be another interpreter).
  find_program(BITEMESH_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT BITEMESH_DEBIAN_PYTHON)
    find_program(BITEMESH_DEBIAN_PYTHON python3 REQUIRED)
  endif()
  # --transfer (issue 26): P1 transfer judged by brute force, text and binary, and its bad requests.
  add_test(NAME cli_transfer COMMAND ${BITEMESH_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/transfer.py
                                     $<TARGET_FILE:bitemesh_cli> ${CMAKE_CURRENT_BINARY_DIR}/transfer)
  # Metrics from solutions and --target-vertices (issue 26): seven cases within 5 %, the fields' intersection.
  add_test(NAME cli_adaptation COMMAND ${BITEMESH_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/adaptation.py
                                       $<TARGET_FILE:bitemesh_cli> ${CMAKE_CURRENT_BINARY_DIR}/adaptation)
  # The adaptation loop with FreeFem++ (examples/adapt-freefem): four cycles, and the convergence
  # rate asserted from what the example prints. Not under the sanitizers, which the solver's
  # ten-second loop would stretch past the budget; the transfer and the Hessian metric it calls
  # are tested under them by cli_transfer and cli_adaptation.
  find_program(BITEMESH_FREEFEM FreeFem++)
  if(BITEMESH_FREEFEM AND NOT BITEMESH_SANITIZE)
    add_test(NAME example_adapt_freefem COMMAND ${BITEMESH_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/examples/adapt-freefem/adapt.py
                                                $<TARGET_FILE:bitemesh_cli> ${CMAKE_CURRENT_BINARY_DIR}/adapt_freefem
                                                --start 250 --cycles 4 --assert)
  elseif(NOT BITEMESH_FREEFEM)
    message(WARNING "FreeFem++ not found: the adaptation example's test is skipped (tools/bootstrap installs it)")
  endif()
  add_test(NAME conformity COMMAND ${BITEMESH_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/conformity/conformity.py
                                   $<TARGET_FILE:bitemesh_cli> ${CMAKE_CURRENT_BINARY_DIR}/conformity
                                   --table ${CMAKE_CURRENT_BINARY_DIR}/conformity/table.md)
  set_tests_properties(conformity PROPERTIES TIMEOUT 900)
  # Every mesh format read back by a reader that is not ours (Debian's meshio for .msh and .vtu).
  # Gmsh reads our .mesh and .msh back where it is installed (tools/bootstrap installs it).
  find_program(BITEMESH_GMSH gmsh)
  if(NOT BITEMESH_GMSH)
    message(WARNING "gmsh not found: cli_read_back checks our files with meshio only (tools/bootstrap installs gmsh)")
    set(BITEMESH_GMSH "")
  endif()
  add_test(NAME cli_read_back COMMAND ${BITEMESH_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/read_back.py
                                      $<TARGET_FILE:bitemesh_cli> ${CMAKE_CURRENT_BINARY_DIR}/read_back ${BITEMESH_GMSH})
  cli_expect(mesh_parts 0 "4 parts on 2 threads" mesh square --size 0.01 --parts 4 --threads 2)
  # A Hessian metric with the gradation off, which biting cannot follow: a warning, not a silent mesh.
  cli_expect(mesh_ungraded_hessian_warns 0 "warning: [0-9]+ triangles where the control spacing asks for about [0-9]+: with the gradation off"
             mesh ${data}/good/grid20.mesh --hessian ${data}/good/grid20_u.sol --hessian-error 0.01 -hgrad -1 -o ${out}/ungraded.mesh)
  cli_expect_without(mesh_graded_hessian_quiet "quality +Q mean" "warning: [0-9]+ triangles where"
             mesh ${data}/good/grid20.mesh --hessian ${data}/good/grid20_u.sol --hessian-error 0.001 -hgrad -1 -o ${out}/graded.mesh)
  # mmg2d's parameter file: -f, or IN.mmg2d beside IN.mesh, is refused rather than silently ignored.
  cli_expect(mesh_mmg_parameter_option 2 "mmg2d's option -f is not supported: mmg2d's parameter file"
             mesh ${data}/dialects/mmg_keywords.mesh --size 0.2 -f ${data}/dialects/mmg_parameters.mmg2d)
  cli_expect(mesh_mmg_parameter_file 2 "mmg_parameters.mmg2d: mmg2d's parameter file lies beside the input"
             mesh ${data}/dialects/mmg_parameters.mesh --size 0.2 -o ${out}/params.mesh)
  cli_expect(mesh_mmg_parameter_file_ignored 0 "wrote +.*params.mesh"
             mesh ${data}/dialects/mmg_parameters.mesh --size 0.2 -o ${out}/params.mesh --ignore-parameter-file)
  # A neighbour's protection point outside a subregion, with no segment near, bit outwards until
  # memory ran out (24 GB, then the OOM killer); now 3142 triangles in 0.1 s.
  cli_expect(mesh_parts_fixed_outside 0 "mesh       [0-9]+ vertices, 31[0-9][0-9] triangles"
             mesh naca0012 --metric iso --parts 5 --threads 1 --max-vertices 1e5)
  cli_expect(mesh_bad_parts 2 "--parts: the part count must be in" mesh square --size 0.01 --parts -2)
  # Boundaries as curves (issue 10): followed by default, kept with --keep-boundary.
  cli_expect(mesh_follows_curves 0 "boundary   84 input vertices -> [0-9]+ \\(5 corners, 0 merged\\); 1 of 5 curves resampled"
             mesh naca0012 --metric iso)
  cli_expect_without(mesh_keep_boundary "quality    Q mean" "curves resampled" mesh naca0012 --metric iso --keep-boundary)
  cli_expect(mesh_required_marker 0 "quality    Q mean" mesh ${data}/good/square_hole.poly --required-marker 2 --size 0.05)
  cli_expect(spacing_default 0 "about [0-9]+ vertices" spacing)
  cli_expect(spacing_poly 0 "8 segments, 1 holes \\(valid\\)" spacing --domain ${data}/good/square_hole.poly --size 0.05)
  # The command fails with the exit code of its kind (2 bad input, 3 over the budget), and says
  # what and where.
  cli_expect(error_crossing 2 "crossing.poly:[0-9]+: segment [0-9]+: segments [0-9]+ and [0-9]+ \\(line [0-9]+\\) cross"
             spacing --domain ${data}/bad/crossing.poly)
  cli_expect(error_truncated 2 "truncated.poly:3: unexpected end of file: expected vertex 3 of 4"
             spacing --domain ${data}/bad/truncated.poly)
  cli_expect(error_missing 2 "none.poly: cannot open the file" spacing --domain ${data}/none.poly)
  cli_expect(error_bad_expression 2 "h1 = '0.1 \\+\\* x'" spacing --size "0.1 +* x")
  cli_expect(error_negative_size 2 "sizes must be finite and positive" spacing --domain square --size "x - 0.5")
  cli_expect(error_budget 3 "over the limit of 1000" spacing --domain square --size 0.001 --max-vertices 1000)
  cli_expect(error_two_metrics 2 "give one metric" spacing --size 0.1 --h1 0.1 --h2 0.1)

  foreach(d square rectangle lshape annulus naca0012)
    cli_expect(mesh_${d}_aniso 0 "edges +[.0-9]+ % in .*the control spacing: (100\\.00|99\\.[0-9]+|98\\.[0-9]+) % of edges in range.*wrote +.*${d}.msh.*wrote +.*${d}.svg.*wrote +.*${d}.json"
               mesh ${d} --metric aniso -o ${out}/${d}.msh -o ${out}/${d}.svg --report ${out}/${d}.json)
  endforeach()
  cli_expect(mesh_main_job 0 "quality +Q mean 0\\.[0-9]+, min 0\\.[0-9]+.*the control spacing: (100\\.00|99\\.[0-9]+) % of edges in range \\(mean [.0-9]+\\), Q mean 0\\.9[0-9]+, min 0\\.[3-9]" mesh naca0012 --metric wall -o ${out}/naca.msh -o ${out}/naca.svg)
  cli_expect(mesh_expression 0 "wrote +.*expr.vtu"
             mesh lshape --h1 0.05 --h2 "0.005 + 0.1*abs(y-1)" --theta 0 -o ${out}/expr.vtu -o ${out}/expr.node)
  cli_expect(mesh_poly 0 "8 segments, 1 holes" mesh ${data}/good/square_hole.poly --size 0.05 -o ${out}/hole.mesh)
  # The mmg2d form on a structured square background with a tensor .sol.
  cli_expect(mesh_mmg2d_form 0 "edges +(100\\.00|99\\.[0-9]+|98\\.[0-9]+) % in.*wrote +.*grid20_out.mesh"
             mesh ${data}/good/grid20.mesh -sol ${data}/good/grid20.sol -out ${out}/grid20_out.mesh -hmin 0.001 -hmax 0.2 -hgrad 1.3)
  # -out (mmg2d) and -o together: both written (once only the last option's files were)
  cli_expect(mesh_out_and_o 0 "wrote +[^ ]*both.svg.*wrote +[^ ]*both.mesh" mesh square --size 0.1 -out ${out}/both.mesh -o ${out}/both.svg)
  cli_expect(mesh_hgrad_off 0 "wrote" mesh square --metric front -hgrad -1 -o ${out}/front.msh)
  cli_expect(quality_other_mesh 0 "in \\[1/sqrt2, sqrt2\\]: [0-9.]+%"
             quality ${data}/good/grid20.mesh -sol ${data}/good/grid20.sol)
  cli_expect(info 0 "Boost +1\\.[0-9]+" info)
  # The options the suite had not run (issue 23): --hessian, --background with another domain,
  # --svg-window, -ar, --quiet, and quality on a .msh.
  # mmg2d's conventions (issue 24, item 5): -in and -met; without -out, in.o.mesh beside in.mesh
  # (a copy in the build tree, so that nothing is written into the sources); -v 0 prints nothing;
  # -hsiz a constant size; mmg2d's other options refused by name, their arguments not taken for DOMAIN.
  file(COPY ${data}/good/grid20.mesh DESTINATION ${out}/mmg_default)
  cli_expect(mmg2d_in_met_default_output 0 "grid20.mesh \\(80 vertices.*wrote +[^ ]*mmg_default/grid20.o.mesh"
             mesh -in ${out}/mmg_default/grid20.mesh -met ${data}/good/grid20.sol -hgrad 1.3)
  cli_expect_without(mmg2d_quiet "^$" "." mesh ${data}/good/grid20.mesh -met ${data}/good/grid20.sol -v 0 -out ${out}/mmg_quiet.mesh)
  cli_expect(mmg2d_hsiz 0 "metric expression h1 = 0.05, h2 = 0.05.*wrote +[^ ]*mmg_hsiz.mesh"
             mesh ${data}/good/grid20.mesh -hsiz 0.05 -nr -out ${out}/mmg_hsiz.mesh)
  cli_expect(mmg2d_unsupported 2 "-noinsert: mmg2d's option -noinsert is not supported: bitemesh places every point by biting"
             mesh ${data}/good/grid20.mesh -met ${data}/good/grid20.sol -noinsert)
  cli_expect(mmg2d_unsupported_with_argument 2 "-nsd: mmg2d's option -nsd is not supported: subdomains are all kept"
             mesh ${data}/good/grid20.mesh -nsd 3)
  cli_expect(mmg2d_in_conflict 2 "-in 'other.mesh' and DOMAIN '[^']*grid20.mesh' name two different files"
             mesh ${data}/good/grid20.mesh -in other.mesh)
  # Binary Medit (issue 24, item 2): written, read back by `quality`, and meshed as a domain, whose
  # mmg2d default output is then in.o.meshb.
  file(MAKE_DIRECTORY ${out}/meshb)
  cli_expect(mesh_writes_meshb 0 "mesh +510 vertices, 938 triangles.*wrote +[^ ]*meshb/grid20_b.meshb"
             mesh ${data}/good/grid20.mesh --size 0.05 -out ${out}/meshb/grid20_b.meshb -o ${out}/meshb/grid20_b.mesh)
  set_tests_properties(cli_mesh_writes_meshb PROPERTIES FIXTURES_SETUP meshb)
  cli_expect(quality_reads_meshb 0 "grid20_b.meshb against .*mesh +510 vertices, 938 triangles"
             quality ${out}/meshb/grid20_b.meshb --size 0.05)
  cli_expect(mmg2d_meshb_default_output 0 "grid20_b.meshb \\([0-9]+ vertices.*wrote +[^ ]*meshb/grid20_b.o.meshb"
             mesh ${out}/meshb/grid20_b.meshb --size 0.05)
  set_tests_properties(cli_quality_reads_meshb cli_mmg2d_meshb_default_output PROPERTIES FIXTURES_REQUIRED meshb)
  # Meshes written by FreeFem (BAMG's dialect) and Gmsh, meshed as domains (tests/data/dialects).
  cli_expect(mesh_ffbamg_dialect 0 "ffbamg_adapted.mesh \\(32 vertices, 32 segments, 0 holes\\).*wrote +[^ ]*ffbamg_out.mesh"
             mesh ${data}/dialects/ffbamg_adapted.mesh --size 0.05 -o ${out}/ffbamg_out.mesh)
  # mmg2d's RequiredEdges kept whole and listed, sequential and in 4 parts (tests/cli/required_edges.py).
  add_test(NAME cli_required_edges COMMAND ${BITEMESH_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/required_edges.py
                                           $<TARGET_FILE:bitemesh_cli> ${data} ${CMAKE_CURRENT_BINARY_DIR}/required_edges)
  cli_expect(mesh_freefem_msh_dialect 0 "freefem_two_regions.msh \\(32 vertices, 32 segments, 0 holes\\).*wrote +[^ ]*freefem_msh_out.mesh"
             mesh ${data}/dialects/freefem_two_regions.msh --size 0.05 -o ${out}/freefem_msh_out.mesh)
  cli_expect(mesh_gmsh_medit_dialect 0 "gmsh_square.mesh \\(12 vertices, 12 segments, 0 holes\\).*wrote +[^ ]*gmsh_medit_out.mesh"
             mesh ${data}/dialects/gmsh_square.mesh --size 0.05 -o ${out}/gmsh_medit_out.mesh)
  cli_expect(mesh_hessian 0 "metric Hessian metric of [^ ]*grid20.mesh \\(error 0.01\\).*wrote +[^ ]*hessian.mesh"
             mesh ${data}/good/grid20.mesh --hessian ${data}/good/grid20_u.sol --hessian-error 0.01 -o ${out}/hessian.mesh)
  # A .sol with two solutions (a scalar u, then a metric, as FreeFem's savesol writes them): the
  # metric is the tensor, the Hessian's field the scalar, and --sol-field picks by position.
  cli_expect(quality_sol_two_solutions 0 "ideal 685: ratio 1\\.168.*36\\.1%.*min 0\\.103 mean 0\\.630"
             quality ${data}/good/grid20.mesh -sol ${data}/good/grid20_u_metric.sol)
  cli_expect(mesh_sol_field_picks 2 "grid20_u_metric.sol:8: vertex 1: size -0\\.999909204 is not positive"
             mesh ${data}/good/grid20.mesh -sol ${data}/good/grid20_u_metric.sol --sol-field 1 -out ${out}/x.mesh)
  cli_expect(mesh_hessian_two_solutions 0 "metric Hessian metric of [^ ]*grid20.mesh \\(error 0.01\\).*wrote +[^ ]*hessian2.mesh"
             mesh ${data}/good/grid20.mesh --hessian ${data}/good/grid20_u_metric.sol --hessian-error 0.01 -o ${out}/hessian2.mesh)
  cli_expect(mesh_sol_field_wrong_type 2 "solution 2 has type 3, not a scalar \\(type 1\\)"
             mesh ${data}/good/grid20.mesh --hessian ${data}/good/grid20_u_metric.sol --sol-field 2 -o ${out}/x.mesh)
  # mmg2d's out.sol beside its out.mesh: the metric at the new vertices; --sol-out none skips it.
  cli_expect(mesh_sol_beside_out 0 "wrote +[^ ]*sol_beside.mesh.*wrote +[^ ]*sol_beside.sol \\(the input metric at its vertices\\)"
             mesh ${data}/good/grid20.mesh -sol ${data}/good/grid20.sol -out ${out}/sol_beside.mesh)
  cli_expect_without(mesh_sol_out_none "wrote +[^ ]*no_sol.mesh" "no_sol.sol"
             mesh ${data}/good/grid20.mesh -sol ${data}/good/grid20.sol -out ${out}/no_sol.mesh --sol-out none)
  cli_expect(mesh_version_text_3 2 "v3.mesh: --mesh-version: a text .mesh is MeshVersionFormatted 1 or 2, not 3"
             mesh square --size 0.2 -o ${out}/v3.mesh --mesh-version 3)
  cli_expect(mesh_background_other_domain 0 "built-in square .*metric background mesh [^ ]*grid20.mesh \\(441 vertices"
             mesh square --background ${data}/good/grid20.mesh --sol ${data}/good/grid20.sol -o ${out}/background.mesh)
  cli_expect(mesh_svg_window 0 "wrote +[^ ]*window.svg"
             mesh lshape --metric layer --svg-window 0.8,1.2,0.8,1.2 -o ${out}/window.svg)
  cli_expect(mesh_svg_window_bad 2 "--svg-window" mesh lshape --svg-window 1,0,0,1 -o ${out}/bad_window.svg)
  cli_expect(mesh_feature_angle 0 "boundary   84 input vertices -> [0-9]+ \\(8 corners" mesh naca0012 --metric iso -ar 20)
  cli_expect(mesh_feature_angle_default 0 "boundary   84 input vertices -> [0-9]+ \\(5 corners" mesh naca0012 --metric iso)
  cli_expect_without(mesh_quiet "^$" "." mesh square --size 0.1 -q -o ${out}/quiet.msh)
  cli_expect(quality_msh 0 "Q histogram.*L histogram" quality ${out}/quiet.msh --size 0.1)
  set_tests_properties(cli_quality_msh PROPERTIES DEPENDS cli_mesh_quiet)
  cli_expect(quality_domain_missing 2 "none.poly: cannot open the file"
             quality ${data}/good/grid20.mesh --metric wall --domain ${data}/none.poly)
  # Bad input: exit 2 with the file, line or entity; budget: 3; usage: 1.
  cli_expect(mesh_missing_file 2 "none.poly: cannot open the file" mesh ${data}/none.poly)
  cli_expect(mesh_malformed_poly 2 "truncated.poly:3: unexpected end of file" mesh ${data}/bad/truncated.poly)
  cli_expect(mesh_sol_count 2 "grid20_short.sol:446: .*vertex 441"
             mesh ${data}/good/grid20.mesh -sol ${data}/bad/grid20_short.sol -out ${out}/x.mesh)
  cli_expect(mesh_nan_metric 2 "grid20_nan.sol:13: value 1 of vertex 8 'nan' is not finite"
             mesh ${data}/good/grid20.mesh -sol ${data}/bad/grid20_nan.sol -out ${out}/x.mesh)
  cli_expect(mesh_budget 3 "over the limit of 1000" mesh square --size 0.001 --max-vertices 1000)
  cli_expect(mesh_unwritable_output 2 "/nonexistent/x.msh: output: the directory '/nonexistent' does not exist"
             mesh square --metric iso -o /nonexistent/x.msh)
  cli_expect(mesh_output_is_directory 2 "output: is a directory" mesh square --metric iso -o ${out}/dir.msh)
  cli_expect(mesh_never_overwrites_input 2 "never overwrites its input"
             mesh ${data}/good/grid20.mesh -sol ${data}/good/grid20.sol -out ${data}/good/grid20.mesh)
  cli_expect(mesh_bad_hgrad 2 "'0.5' is not a gradation" mesh square --hgrad 0.5)
  cli_expect(mesh_bad_usage 1 "unrecognised option '--bogus'" mesh square --bogus)
  cli_expect(mesh_help 0 "Examples:.*-sol in.sol -out out.mesh" mesh --help)

  # The malformed-input corpus: every file of tests/data/bad and every bad option, with its exit code
  # and message (tests/data/bad/cases.txt).
  if(BITEMESH_SANITIZE)
    set(limit_memory OFF)  # the sanitizers reserve terabytes of address space
  else()
    set(limit_memory ON)
  endif()
  add_test(NAME cli_bad_inputs
    COMMAND ${CMAKE_COMMAND} -DBITEMESH=$<TARGET_FILE:bitemesh_cli> -DCASES=${data}/bad/cases.txt
            -DBAD=${data}/bad -DGOOD=${data}/good -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_inputs
            -DLIMIT_MEMORY=${limit_memory} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_inputs.cmake)
  set_tests_properties(cli_bad_inputs PROPERTIES TIMEOUT 1200)
endif()

# find_package(bitemesh) from a separate project against an install tree. Sanitized builds skip it:
# their static library needs the sanitizer runtime that a plain consumer does not link.
option(BITEMESH_TEST_PACKAGE "Test the installed CMake package with a consumer project" ON)
if(BITEMESH_TEST_PACKAGE AND NOT BITEMESH_SANITIZE)
  add_test(NAME package_consumer
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
      -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(package_consumer PROPERTIES TIMEOUT 300)
endif()

# The Python module (issue 27): pytest from Debian's python3-pytest, on the interpreter the module
# was built for. test_mesh.py: arrays in and out, the command line's meshes byte for byte, meshio,
# bad input, threads; test_process.py: Ctrl-C, peak memory against the command line, the install.
if(BITEMESH_PYTHON_BUILT)
  set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "BITEMESH_BUILD_DIR=${PROJECT_BINARY_DIR}")
  if(TARGET bitemesh_cli)
    list(APPEND python_env "BITEMESH_CLI=$<TARGET_FILE:bitemesh_cli>")
  endif()
  foreach(suite mesh process)
    add_test(NAME python_${suite}
             COMMAND ${BITEMESH_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python_${suite}
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${python_env}" TIMEOUT 900)
  endforeach()
  # examples/python: the airfoil drawn by Q (a PNG and a .msh), and the NumPy adaptation loop,
  # whose last mesh must beat a uniform one of the same count in L2 and L-infinity.
  add_test(NAME example_python_airfoil COMMAND ${BITEMESH_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/airfoil.py
                                               ${CMAKE_CURRENT_BINARY_DIR}/example_python/airfoil.png)
  add_test(NAME example_python_adapt COMMAND ${BITEMESH_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/adapt.py --check)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/example_python)
  set_tests_properties(example_python_airfoil example_python_adapt PROPERTIES ENVIRONMENT "${python_env};MPLBACKEND=Agg")
endif()

# Fuzz targets and the replay of their corpus.
add_subdirectory(fuzz)

# The C API from a C program.
add_executable(capi_test capi/capi_test.c)
target_link_libraries(capi_test PRIVATE bitemesh::bitemesh m)
set_target_properties(capi_test PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON LINKER_LANGUAGE CXX)
bitemesh_warnings(capi_test)
add_test(NAME capi_test COMMAND capi_test ${CMAKE_CURRENT_SOURCE_DIR}/data/good ${CMAKE_CURRENT_BINARY_DIR})

# The benchmark comparison tool's own tests (python3, standard library).
find_program(BITEMESH_PYTHON3 python3)
if(BITEMESH_PYTHON3 AND BITEMESH_BUILD_TOOLS)
  # SIGINT / SIGTERM while meshing and while writing: no partial or temporary output left.
  add_test(NAME cli_signals_leave_no_partial_output
    COMMAND ${BITEMESH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/signals.py $<TARGET_FILE:bitemesh_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/cli_signals)
  set_tests_properties(cli_signals_leave_no_partial_output PROPERTIES TIMEOUT 900)
endif()
if(BITEMESH_PYTHON3)
  add_test(NAME bench_compare_selftest COMMAND ${BITEMESH_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/test_bench_compare.py)
endif()

# Every other test of this directory gets a time limit too, where it has none of its own (the
# GoogleTest cases get theirs from bitemesh_test()).
bitemesh_default_timeouts(${CMAKE_CURRENT_SOURCE_DIR} 600)
