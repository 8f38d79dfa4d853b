find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(nearfield_test_main STATIC test_main.cpp)
target_link_libraries(nearfield_test_main PUBLIC Catch2::Catch2)
# Catch2 v2's whole implementation is this one file: 64 s at -O2, the build's longest
# compile and on its critical path. It runs the tests, it is not under test: -O0 (after
# the build type's -O2 on the command line, so it wins) compiles it in a fraction of that.
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS -O0)
# The libraries that make a light field from a luminaire (tests/support/converted.h keys
# its shared acquisitions on their builds), '|'-separated.
target_compile_definitions(nearfield_test_main PUBLIC
    NEARFIELD_CHAIN_LIBRARIES="$<TARGET_FILE:nearfield_simulator>|$<TARGET_FILE:nearfield_converter>|$<TARGET_FILE:nearfield_runtime>|$<TARGET_FILE:nearfield_format>|$<TARGET_FILE:nearfield_core>")

# One executable per library, its tests mirroring the library's headers.
add_executable(test_sdk
    sdk/test_wall_map.cpp
    sdk/test_bspline.cpp
    sdk/test_overlap.cpp
    sdk/test_gram.cpp
    sdk/test_dual.cpp
    sdk/test_light_field.cpp
    sdk/test_emission.cpp
    sdk/test_light_source.cpp
    sdk/test_cylinder.cpp
    sdk/test_nonnegative.cpp
    sdk/portable_path.cpp
    sdk/test_progress.cpp
    sdk/test_output_file.cpp
    sdk/test_error.cpp
    sdk/test_camera.cpp
    sdk/test_size_limit.cpp)
target_link_libraries(test_sdk PRIVATE nearfield::converter nearfield_test_main OpenImageIO::OpenImageIO)
target_compile_definitions(test_sdk PRIVATE
    NEARFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" NEARFIELD_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
nearfield_warnings(test_sdk)
# -w NoTests: a test whose name ctest mangles (a ';' splits it) matches nothing and must
# fail, not pass silently.
catch_discover_tests(test_sdk EXTRA_ARGS -w NoTests TEST_SPEC "~[large]")
catch_discover_tests(test_sdk EXTRA_ARGS -w NoTests TEST_SPEC "[large]" TEST_PREFIX "large: " PROPERTIES LABELS large)
# The light field's portable evaluation path (the default one uses AVX2+FMA where present).
add_test(NAME "light field: the portable (non-AVX2) path passes the same tests" COMMAND test_sdk -w NoTests "[light_field]")
set_tests_properties("light field: the portable (non-AVX2) path passes the same tests" PROPERTIES ENVIRONMENT NEARFIELD_SCALAR=1)

add_executable(test_format
    format/test_nfl_io.cpp
    format/test_corrupt_corpus.cpp
    format/test_mosaic.cpp)
target_link_libraries(test_format PRIVATE nearfield::format nearfield_test_main)
target_compile_definitions(test_format PRIVATE
    NEARFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" NEARFIELD_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
nearfield_warnings(test_format)
catch_discover_tests(test_format EXTRA_ARGS -w NoTests TEST_SPEC "~[large]~[sample]")
catch_discover_tests(test_format EXTRA_ARGS -w NoTests TEST_SPEC "[large]" TEST_PREFIX "large: " PROPERTIES LABELS large)

target_include_directories(nearfield_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(test_plugins plugins/test_simulator.cpp plugins/test_converter.cpp plugins/test_far_field.cpp plugins/test_cylindrical.cpp
    plugins/test_light_source_files.cpp
    e2e/test_disk_chain.cpp)
target_link_libraries(test_plugins PRIVATE nearfield::simulator nearfield_test_main OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
target_compile_definitions(test_plugins PRIVATE NEARFIELD_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
nearfield_warnings(test_plugins)
# Labels: e2e (whole chains checked for accuracy) and slow (unit tests on a full simulated
# acquisition, minutes under ASan); the sanitizer run leaves both out (scripts/test).
catch_discover_tests(test_plugins EXTRA_ARGS -w NoTests TEST_SPEC "~[e2e]~[slow]")
catch_discover_tests(test_plugins EXTRA_ARGS -w NoTests TEST_SPEC "[e2e]" PROPERTIES LABELS e2e)
catch_discover_tests(test_plugins EXTRA_ARGS -w NoTests TEST_SPEC "[slow]~[e2e]" PROPERTIES LABELS slow)

# The corrupt corpus generator (scripts/make-corrupt-corpus); not run by ctest.
add_executable(make_corrupt_corpus format/make_corrupt_corpus.cpp)
target_link_libraries(make_corrupt_corpus PRIVATE nearfield::format)

# Command-line contract (docs/DESIGN.md §7) on a sample file written by a fixture.
add_test(NAME "cli: write sample" COMMAND test_format "[sample]")
set_tests_properties("cli: write sample" PROPERTIES FIXTURES_SETUP sample_nfl)
set(sample ${CMAKE_CURRENT_BINARY_DIR}/sample.nfl)
# nearfield COMMAND --help: that command's options with their defaults (CLI11's help), exit 0.
add_test(NAME "cli: render --help prints the render command's options" COMMAND nearfield_cli render --help)
set_tests_properties("cli: render --help prints the render command's options" PROPERTIES
    PASS_REGULAR_EXPRESSION "Usage: nearfield render [[]OPTIONS[]] [[]FILE.nfl[]].*--wall-distance D.*--k INT=0: chosen from the photons.*--scene FILE.gltf")
# The defaults shown are the library structs' (nearfield::ConvertOptions{}.dual), not retyped.
add_test(NAME "cli: convert --help lists --dual with the library's default exact"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> convert --help | grep -E -- '^ +--dual [^ ]*=exact '")
add_test(NAME "cli: --version prints the project version" COMMAND nearfield_cli --version)
set_tests_properties("cli: --version prints the project version" PROPERTIES
    PASS_REGULAR_EXPRESSION "^nearfield ${PROJECT_VERSION}\n$")
# A bad command line: one line on stderr naming the option, exit 1 (as a library error).
add_test(NAME "cli: convert refuses an unknown option by name"
    COMMAND sh -c "err=$($<TARGET_FILE:nearfield_cli> convert manifest.json -o out.nfl --frobnicate 2>&1 >/dev/null); echo \"exit $?: $err\"")
set_tests_properties("cli: convert refuses an unknown option by name" PROPERTIES
    PASS_REGULAR_EXPRESSION "^exit 1: nearfield convert: [^\n]*--frobnicate[^\n]*\n$")
add_test(NAME "cli: render refuses a negative --k by name"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> render ${CMAKE_CURRENT_BINARY_DIR}/sample.nfl --wall-distance 1 --method photons --photons 1000 --k -1 --out ${CMAKE_CURRENT_BINARY_DIR}/k-refused; test $? -eq 1")
set_tests_properties("cli: render refuses a negative --k by name" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "--k.*0 [(]chosen from the photons[)] or 1..1e9")
add_test(NAME "cli: --help of an unknown command fails with the usage" COMMAND nearfield_cli frobnicate --help)
set_tests_properties("cli: --help of an unknown command fails with the usage" PROPERTIES WILL_FAIL ON)
add_test(NAME "cli: check accepts a valid file" COMMAND nearfield_cli check ${sample})
set_tests_properties("cli: check accepts a valid file" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "^ok: .*sample.nfl \\(72 coefficients, crc32c:[0-9a-f]+\\)")
add_test(NAME "cli: check rejects a corrupt file with one line"
    COMMAND nearfield_cli check ${PROJECT_SOURCE_DIR}/tests/data/corrupt/bitflip_last_coefficient.nfl)
set_tests_properties("cli: check rejects a corrupt file with one line" PROPERTIES WILL_FAIL ON)
add_test(NAME "cli: check message names the problem"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> check ${PROJECT_SOURCE_DIR}/tests/data/corrupt/degree_12.nfl; test $? -eq 1")
set_tests_properties("cli: check message names the problem" PROPERTIES
    PASS_REGULAR_EXPRESSION "invalid: BadValue: file .*degree_12.nfl': field 'nearfield.basis_s.degree': degree out of range: expected 0…9, found 12")
add_test(NAME "cli: info --json replaces bytes that are not UTF-8 instead of failing"
    COMMAND nearfield_cli info ${CMAKE_CURRENT_BINARY_DIR}/sample_latin1.nfl --json)
set_tests_properties("cli: info --json replaces bytes that are not UTF-8 instead of failing" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "\"software\": \"Mesures .+clair.+es .+ lab\"")
add_test(NAME "cli: info --json has the contract fields" COMMAND nearfield_cli info ${sample} --json)
set_tests_properties("cli: info --json has the contract fields" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "\"basis_m\": {[^}]*\"count\": \\[[^]]*4,[^]]*3[^]]*\\],[^}]*\"degree\": 2.*\"channels\": \\[[^]]*\"Y\".*\"configuration\": \"planar\".*\"flux\": [-0-9.e]+.*\"plane_m_z_m\": 1.05.*\"plane_s_z_m\": 0.3.*\"units\": \"radiometric\"")


add_executable(test_interchange interchange/test_ies.cpp interchange/test_eulumdat.cpp interchange/test_tm25.cpp
    interchange/test_nonnegative_exports.cpp interchange/test_reader_corpus.cpp)
target_link_libraries(test_interchange PRIVATE nearfield::interchange nearfield::simulator nearfield_test_main)
target_compile_definitions(test_interchange PRIVATE NEARFIELD_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}" NEARFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    NEARFIELD_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
nearfield_warnings(test_interchange)
catch_discover_tests(test_interchange EXTRA_ARGS -w NoTests TEST_SPEC "~[large]~[e2e]")
catch_discover_tests(test_interchange EXTRA_ARGS -w NoTests TEST_SPEC "[e2e]~[large]" PROPERTIES LABELS e2e)
# The headlight's non-negative chain measures accuracy (4 min under ASan, 1 min without):
# labelled large, left out of the sanitizer run as the other accuracy-at-scale tests are.
# COST: the two longest tests of the suite (~2 min each) start first under ctest -j2; a
# fresh build folder has no timings of its own and would start them last (CI: a 2-minute tail).
catch_discover_tests(test_interchange EXTRA_ARGS -w NoTests TEST_SPEC "[large]" TEST_PREFIX "large: " PROPERTIES LABELS large COST 130)

add_executable(test_renderer renderer/test_scene.cpp renderer/test_photon_map.cpp renderer/test_caustic.cpp
    renderer/test_embree_device.cpp)
target_link_libraries(test_renderer PRIVATE nearfield::renderer nearfield::simulator nearfield_test_main embree)
# The plugins' private Embree device (its errors as exceptions), tested directly.
target_include_directories(test_renderer PRIVATE ${PROJECT_SOURCE_DIR}/plugins/common)
target_compile_definitions(test_renderer PRIVATE
    NEARFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" NEARFIELD_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
nearfield_warnings(test_renderer)
catch_discover_tests(test_renderer EXTRA_ARGS -w NoTests TEST_SPEC "~[large]~[e2e]")
catch_discover_tests(test_renderer EXTRA_ARGS -w NoTests TEST_SPEC "[large]" TEST_PREFIX "large: " PROPERTIES LABELS large COST 110)

# render --scene: the light field from the glTF luminaire node; bad scenes give one line.
add_test(NAME "cli: render a glTF scene, and bad scenes fail clearly"
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/cli/render_scene.sh $<TARGET_FILE:nearfield_cli> ${PROJECT_SOURCE_DIR}
            ${sample} ${CMAKE_CURRENT_BINARY_DIR}/cli-render-scene)
set_tests_properties("cli: render a glTF scene, and bad scenes fail clearly" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "^ok")

# Issue 32's acceptance: render's photon-map defaults on the converted disk within 0.6% RMS of
# its closed form at 1.2 and 3 m (the script says why 0.6%). 10^8 photons a wall: ~2 minutes
# on two cores, labelled e2e (left out of the sanitizer run, as the other accuracy chains).
add_test(NAME "cli: render's photon defaults: the disk's walls within 0.6% of the closed form at 1.2 and 3 m"
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/cli/photon_defaults.sh $<TARGET_FILE:nearfield_cli>
            ${CMAKE_CURRENT_BINARY_DIR}/cli-photon-defaults)
set_tests_properties("cli: render's photon defaults: the disk's walls within 0.6% of the closed form at 1.2 and 3 m"
    PROPERTIES PASS_REGULAR_EXPRESSION "photon defaults cli: ok" FAIL_REGULAR_EXPRESSION "FAIL:"
    LABELS e2e TIMEOUT 900 COST 120)

# The output rule (issue 33, output_file.h): every command that writes refuses a FIFO, a
# folder, a device node and each input as an output, and two outputs that are one file,
# before any work, leaving the target as it was; links are followed; the wall-map readers
# refuse what is not a regular file.
foreach(section writers-a writers-b inputs readers)
    set(t "cli: outputs (${section}): no device, FIFO, folder or input replaced, no two outputs one file")
    add_test(NAME "${t}"
        COMMAND sh ${PROJECT_SOURCE_DIR}/tests/cli/outputs.sh $<TARGET_FILE:nearfield_cli> ${sample}
                ${PROJECT_SOURCE_DIR}/../shared/data/tm25/Cyl10k.1.tm25ray ${CMAKE_CURRENT_BINARY_DIR}/cli-outputs ${section})
    set_tests_properties("${t}" PROPERTIES FIXTURES_REQUIRED sample_nfl
        PASS_REGULAR_EXPRESSION "outputs cli: ${section} ok" FAIL_REGULAR_EXPRESSION "FAIL:")
endforeach()

# Values that became bad data: control characters in header strings, a non-finite
# efficacy, a full well of 0, a ray count that wraps; refused by name (and the options the
# field stands for), nothing written. A run stopped by Ctrl-C leaves no empty output folder.
add_test(NAME "cli: control characters, non-finite efficacy, zero full well and wrapping ray counts are refused, by option; Ctrl-C leaves nothing"
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/cli/values.sh $<TARGET_FILE:nearfield_cli> ${sample} ${CMAKE_CURRENT_BINARY_DIR}/cli-values)
set_tests_properties("cli: control characters, non-finite efficacy, zero full well and wrapping ray counts are refused, by option; Ctrl-C leaves nothing"
    PROPERTIES FIXTURES_REQUIRED sample_nfl PASS_REGULAR_EXPRESSION "values cli: ok" FAIL_REGULAR_EXPRESSION "FAIL:")

# The hostile-value sweep of the command line (issue 33): every value option of every
# command, as CLI11's help lists them, x {nan, ±inf, 0, -1, 2^64-1, 1e300, 1e-300, empty, a
# control character, a word}: exit 0 or one clear error line, never a crash, a hang (60 s) or a
# non-finite result. Needs a Python 3 interpreter (standard library only).
find_program(NEARFIELD_PYTHON3 NAMES python3)
if(NEARFIELD_PYTHON3)
    add_test(NAME "cli: every option survives hostile values (the sweep)"
        COMMAND ${NEARFIELD_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/cli/sweep.py $<TARGET_FILE:nearfield_cli> ${sample}
                ${PROJECT_SOURCE_DIR}/../shared/data/tm25/Cyl10k.1.tm25ray
                ${PROJECT_SOURCE_DIR}/tests/data/scenes/mirror_wall.gltf ${CMAKE_CURRENT_BINARY_DIR}/cli-sweep 3)
    set_tests_properties("cli: every option survives hostile values (the sweep)" PROPERTIES
        FIXTURES_REQUIRED sample_nfl PASS_REGULAR_EXPRESSION "sweep cli: ok" FAIL_REGULAR_EXPRESSION "FAIL:"
        TIMEOUT 600 LABELS sweep)
    # docs/CLI.md is the tool's --help, generated (scripts/cli-reference): an option changed
    # without regenerating it fails here with the diff.
    add_test(NAME "docs: docs/CLI.md is current (scripts/cli-reference --check)"
        COMMAND ${NEARFIELD_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/cli-reference --check
                --nearfield $<TARGET_FILE:nearfield_cli>)
endif()

# intensity: the (C, gamma) table as CSV, 24 C planes x 19 gamma angles, the peak printed.
add_test(NAME "cli: intensity writes the (C, gamma) table"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> intensity ${sample} -o ${CMAKE_CURRENT_BINARY_DIR}/sample_intensity.csv && head -2 ${CMAKE_CURRENT_BINARY_DIR}/sample_intensity.csv | tail -1 && wc -l < ${CMAKE_CURRENT_BINARY_DIR}/sample_intensity.csv")
set_tests_properties("cli: intensity writes the (C, gamma) table" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "24 C planes x 19 gamma angles.*gamma_deg.C_deg,0,15,30,[0-9,]*,345[^0-9]*21")

# export: the far field as an IES file; a radiometric file needs --efficacy.
# luminance: what a camera sees of the luminaire, an EXR and a PNG written whole.
add_test(NAME "cli: luminance writes the camera's EXR and PNG"
    COMMAND sh -c "rm -f ${CMAKE_CURRENT_BINARY_DIR}/sample_luminance.* && $<TARGET_FILE:nearfield_cli> luminance ${sample} --camera 0,0,3 --fov 10 -o ${CMAKE_CURRENT_BINARY_DIR}/sample_luminance && ls ${CMAKE_CURRENT_BINARY_DIR} | grep -c 'sample_luminance'")
set_tests_properties("cli: luminance writes the camera's EXR and PNG" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "sample_luminance.exr and .*sample_luminance.png.*\n2\n")
add_test(NAME "cli: export writes an IES LM-63 file"
    COMMAND nearfield_cli export ${sample} --ies ${CMAKE_CURRENT_BINARY_DIR}/sample.ies --efficacy 683 --c-step 2.5 --gamma-step 0.5)
set_tests_properties("cli: export writes an IES LM-63 file" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "IES LM-63-2002, type C, 181 vertical x 145 horizontal angles, peak .* the table holding 100.0.% of the file's flux")
# The sample's beam is narrow: 30 x 10 degrees misses it (issue 15: a grid too coarse for the
# beam is refused, naming the flux it holds); left out, the steps are chosen.
add_test(NAME "cli: export refuses an IES grid too coarse for the beam, and chooses one"
    COMMAND sh -c "rm -f ${CMAKE_CURRENT_BINARY_DIR}/coarse.ies; $<TARGET_FILE:nearfield_cli> export ${sample} --ies ${CMAKE_CURRENT_BINARY_DIR}/coarse.ies --efficacy 683 --c-step 30 --gamma-step 10; echo status $?; test ! -e ${CMAKE_CURRENT_BINARY_DIR}/coarse.ies && $<TARGET_FILE:nearfield_cli> export ${sample} --ies ${CMAKE_CURRENT_BINARY_DIR}/coarse.ies --efficacy 683")
set_tests_properties("cli: export refuses an IES grid too coarse for the beam, and chooses one" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "grid 30 x 10 deg .C x gamma.': the IES grid is too coarse for this beam: expected a table within 0.5% of the light field's flux .*status 1.*steps chosen for the beam.*holding (99.[5-9]|100.[0-4]).%")
add_test(NAME "cli: export refuses a radiometric file without an efficacy"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> export ${sample} --ies ${CMAKE_CURRENT_BINARY_DIR}/no.ies; test $? -eq 1")
set_tests_properties("cli: export refuses a radiometric file without an efficacy" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "field 'efficacy'.*lm/W > 0 for a radiometric light field")

# The planar rig's geometry knobs (the far-field rig of test_far_field.cpp): the grid is
# re-sized to the footprint (6 positions at 5 cm, 15 mm spacing) plus 6 of margin per side.
add_test(NAME "cli: simulate with the rig's geometry knobs re-sizes the filter grid"
    COMMAND nearfield_cli simulate --luminaire point --filter-distance 0.05 --filter-spacing 0.015 --margin 6
            --screen-spacing 0.03276 --rays 1000000 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-farfield-rig)
set_tests_properties("cli: simulate with the rig's geometry knobs re-sizes the filter grid" PROPERTIES
    PASS_REGULAR_EXPRESSION "18 x 18 filter positions")
add_test(NAME "cli: the cylindrical rig takes a margin too"
    COMMAND nearfield_cli simulate --luminaire disk --rig cylindrical --margin 0 --rays 100000 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-cyl-margin)
set_tests_properties("cli: the cylindrical rig takes a margin too" PROPERTIES PASS_REGULAR_EXPRESSION "16 x 16 filter positions")
add_test(NAME "cli: simulate refuses a negative margin"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> simulate --luminaire point --margin -1 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-bad-margin; test $? -eq 1")
set_tests_properties("cli: simulate refuses a negative margin" PROPERTIES
    PASS_REGULAR_EXPRESSION "filter_margin.*a number of positions >= 0")

# render --compare-to: a wall against the same wall rendered before gives exactly zero and a
# peak ratio of 1 (the plumbing; compare's metrics have their own tests), and a folder
# without the wall is named.
add_test(NAME "cli: render --compare-to measures each wall against the folder's"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> render ${sample} --wall-distance 1.2 --method quadrature --near-field --no-difference --pixels 31 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-cmp-a >/dev/null && $<TARGET_FILE:nearfield_cli> render ${sample} --wall-distance 1.2 --method quadrature --near-field --no-difference --pixels 31 --compare-to ${CMAKE_CURRENT_BINARY_DIR}/cli-cmp-a --out ${CMAKE_CURRENT_BINARY_DIR}/cli-cmp-b")
set_tests_properties("cli: render --compare-to measures each wall against the folder's" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "cli-cmp-a/wall_120cm.exr: lit region [^\n]*RMS 0.0000% of peak, max 0.0000% of peak, peak ratio 1.0000")
add_test(NAME "cli: render --compare-to names a missing reference"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> render ${sample} --wall-distance 1.2 --method quadrature --near-field --no-difference --pixels 31 --compare-to ${CMAKE_CURRENT_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/cli-cmp-c; test $? -eq 1")
set_tests_properties("cli: render --compare-to names a missing reference" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "wall_120cm.exr")

# Ground truth: a windowed wall and a wide (±30°) one from the same rays (the headlight: the
# disk's walls are exact integrals, 241² of them slow), and none refused.
add_test(NAME "cli: ground-truth traces windowed and wide walls in one pass"
    COMMAND nearfield_cli ground-truth --luminaire headlight --wall-distance 3 --window-deg -5,-5,5,5 --pixel-deg 1
            --wide-wall-distance 1.2 --rays 100000 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-gt-two)
set_tests_properties("cli: ground-truth traces windowed and wide walls in one pass" PROPERTIES
    PASS_REGULAR_EXPRESSION "wall_300cm.exr \\(peak [0-9.e-]+ W/m.2\\)\nground-truth: [^\n]*wall_120cm.exr")
add_test(NAME "cli: ground-truth without a wall is refused"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> ground-truth --luminaire disk --out ${CMAKE_CURRENT_BINARY_DIR}/cli-gt-none; test $? -eq 1")
set_tests_properties("cli: ground-truth without a wall is refused" PROPERTIES PASS_REGULAR_EXPRESSION "at least one wall distance")

add_test(NAME "cli: ground-truth refuses a NaN wide wall distance"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> ground-truth --luminaire headlight --wide-wall-distance nan --rays 1000 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-gt-nan; test $? -eq 1")
set_tests_properties("cli: ground-truth refuses a NaN wide wall distance" PROPERTIES
    PASS_REGULAR_EXPRESSION "field 'wall distance'.*a finite distance > 0 m, found nan")

# TM-25: a measured ray file "measured" by the rig (then `convert` puts it in the basis), and
# rays exported from a light field.
add_test(NAME "cli: simulate a TM-25 ray file through the rig"
    COMMAND nearfield_cli simulate --luminaire tm25
            --ray-file ${PROJECT_SOURCE_DIR}/../shared/data/tm25/rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY
            --rig planar --rays 2000000 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-tm25)
set_tests_properties("cli: simulate a TM-25 ray file through the rig" PROPERTIES
    PASS_REGULAR_EXPRESSION "\"type\":\"ray file\".*\"rays\":100000.*\"unit\":\"lm\".*2000000 rays in")
add_test(NAME "cli: import a TM-25 ray file into the basis directly"
    COMMAND nearfield_cli import
            ${PROJECT_SOURCE_DIR}/../shared/data/tm25/rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY
            -o ${CMAKE_CURRENT_BINARY_DIR}/cli-led-direct.nfl)
set_tests_properties("cli: import a TM-25 ray file into the basis directly" PROPERTIES
    PASS_REGULAR_EXPRESSION "53404 of 100000 rays projected \\(180 of 337 lm. the rest beyond 45 deg of \\+z\\), 16 x 16 x 135 x 135 coefficients, flux 179.9")
add_test(NAME "cli: an absurd thread count is refused by name, not aborted"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> import ${PROJECT_SOURCE_DIR}/../shared/data/tm25/rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY -o ${CMAKE_CURRENT_BINARY_DIR}/threads.nfl --threads 40000; test $? -eq 1")
set_tests_properties("cli: an absurd thread count is refused by name, not aborted" PROPERTIES
    PASS_REGULAR_EXPRESSION "field 'threads'.*1024.*40000")
add_test(NAME "cli: import names a missing ray file"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> import ${CMAKE_CURRENT_BINARY_DIR}/no.tm25ray -o ${CMAKE_CURRENT_BINARY_DIR}/no.nfl; test $? -eq 1")
set_tests_properties("cli: import names a missing ray file" PROPERTIES PASS_REGULAR_EXPRESSION "no.tm25ray")
add_test(NAME "cli: export rays as a TM-25 file"
    COMMAND nearfield_cli export ${sample} --tm25 ${CMAKE_CURRENT_BINARY_DIR}/sample.tm25ray --rays 1000 --clamp)
set_tests_properties("cli: export rays as a TM-25 file" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "IES TM-25, 1000 rays drawn as max\\(L, 0\\) of a signed file")
# convert --nonnegative: the solver's report, check, info's sign fields, TM-25 export.
add_test(NAME "cli: convert --nonnegative writes a non-negative file that check, info and export take"
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/cli/nonnegative.sh $<TARGET_FILE:nearfield_cli> ${CMAKE_CURRENT_BINARY_DIR}/cli-nonnegative)
set_tests_properties("cli: convert --nonnegative writes a non-negative file that check, info and export take" PROPERTIES
    PASS_REGULAR_EXPRESSION "nonnegative cli: ok")
add_test(NAME "cli: export refuses a signed file as a TM-25 ray file"
    COMMAND sh -c "$<TARGET_FILE:nearfield_cli> export ${sample} --tm25 ${CMAKE_CURRENT_BINARY_DIR}/refused.tm25ray --rays 1000; test $? -eq 1 && test ! -e ${CMAKE_CURRENT_BINARY_DIR}/refused.tm25ray")
set_tests_properties("cli: export refuses a signed file as a TM-25 ray file" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "signed light field is not a ray file.*--nonnegative")
add_test(NAME "cli: export writes an EULUMDAT file"
    COMMAND nearfield_cli export ${sample} --ldt ${CMAKE_CURRENT_BINARY_DIR}/sample.ldt --efficacy 683)
set_tests_properties("cli: export writes an EULUMDAT file" PROPERTIES FIXTURES_REQUIRED sample_nfl
    PASS_REGULAR_EXPRESSION "EULUMDAT, [0-9]+ C-planes x [0-9]+ gamma angles, steps chosen for the beam in cd/klm of .* holding (99.[5-9]|100.[0-4]).% of it")
# Progress: the tool draws the library's reports as a bar on stderr when asked (or on a
# terminal), and the library alone draws nothing.
add_test(NAME "cli: NEARFIELD_PROGRESS=1 draws the progress bar, ending with the time taken"
    COMMAND nearfield_cli simulate --luminaire disk --rig planar --preset small --rays 200000
            --out ${CMAKE_CURRENT_BINARY_DIR}/cli-progress)
set_tests_properties("cli: NEARFIELD_PROGRESS=1 draws the progress bar, ending with the time taken" PROPERTIES
    ENVIRONMENT NEARFIELD_PROGRESS=1
    PASS_REGULAR_EXPRESSION "simulate +\\[#+\\] 100.0% 200.0k/200.0k rays, .* took [0-9]+s")
add_test(NAME "cli: NEARFIELD_PROGRESS=0 draws no bar"
    COMMAND nearfield_cli simulate --luminaire disk --rig planar --preset small --rays 200000
            --out ${CMAKE_CURRENT_BINARY_DIR}/cli-progress-off)
set_tests_properties("cli: NEARFIELD_PROGRESS=0 draws no bar" PROPERTIES
    ENVIRONMENT NEARFIELD_PROGRESS=0 FAIL_REGULAR_EXPRESSION "took|\\[#")

# ThreadSanitizer (scripts/test --tsan): every test tagged [threads], each of which runs the
# library's parallel paths (conversion, the solver, quadrature, photon tracing, samplers,
# concurrent writers) with several threads and checks a result.
if(NEARFIELD_TSAN)
    foreach(t test_sdk test_plugins test_renderer test_interchange)
        catch_discover_tests(${t} EXTRA_ARGS -w NoTests TEST_SPEC "[threads]" TEST_PREFIX "tsan: " PROPERTIES LABELS tsan)
    endforeach()
endif()
