/* test_api_names.c — the public numbering and names of the enumerations every layer shares
 * (include/breakshot/breakshot.h is their one definition; their names are one table each), checked
 * against the values the documentation gives (docs/api.md, docs/physics.md "Events",
 * docs/streak.md): a renumbered constant or a renamed entry of a name table fails here, and the
 * trajectory reader takes back exactly the names the writer writes. */
#include <criterion/criterion.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "breakshot/breakshot.h"
#include "testutil.h"

typedef struct {
    int value, number;
    const char *name;
} named;

Test(api_names, states_are_numbered_and_named_as_documented)
{
    static const named want[] = {{BS_STATE_UNKNOWN, -1, "unknown"},    {BS_STATE_STATIONARY, 0, "stationary"},
                                 {BS_STATE_SPINNING, 1, "spinning"},   {BS_STATE_SLIDING, 2, "sliding"},
                                 {BS_STATE_ROLLING, 3, "rolling"},     {BS_STATE_POCKETED, 4, "pocketed"}};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++) {
        cr_expect_eq(want[i].value, want[i].number, "%s is numbered %d, not %d", want[i].name, want[i].value,
                     want[i].number);
        cr_expect_str_eq(bs_state_name((bs_state)want[i].number), want[i].name);
    }
    cr_expect_str_eq(bs_state_name((bs_state)5), "unknown", "one past the last state has no name");
}

Test(api_names, event_types_are_numbered_and_named_as_documented)
{
    static const named want[] = {{BS_EVENT_BALL, 0, "ball"}, {BS_EVENT_CUSHION, 1, "cushion"},
                                 {BS_EVENT_POINT, 2, "point"}, {BS_EVENT_POCKET, 3, "pocket"},
                                 {BS_EVENT_ROLL, 4, "roll"}, {BS_EVENT_SPIN, 5, "spin"},
                                 {BS_EVENT_STOP, 6, "stop"}, {BS_EVENT_STRIKE, 7, "strike"}};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++) {
        cr_expect_eq(want[i].value, want[i].number, "%s is numbered %d, not %d", want[i].name, want[i].value,
                     want[i].number);
        cr_expect_str_eq(bs_event_name((bs_event_type)want[i].number), want[i].name);
    }
    cr_expect_str_eq(bs_event_name((bs_event_type)8), "?", "one past the last event type has no name");
}

Test(api_names, verdicts_and_report_statuses_are_numbered_and_named_as_documented)
{
    static const named want[] = {{BS_VERDICT_PASS, 0, "pass"}, {BS_VERDICT_FAIL, 1, "fail"},
                                 {BS_VERDICT_INCONCLUSIVE, 2, "inconclusive"}, {BS_VERDICT_HIDDEN, 3, "hidden"}};
    for (size_t i = 0; i < sizeof want / sizeof *want; i++) {
        cr_expect_eq(want[i].value, want[i].number, "%s is numbered %d, not %d", want[i].name, want[i].value,
                     want[i].number);
        cr_expect_str_eq(bs_verdict_name((bs_verdict)want[i].number), want[i].name);
    }
    /* the report's status is breakshot-streak's exit status (docs/streak.md) */
    cr_expect_eq(BS_STREAK_VERIFIED, 0);
    cr_expect_eq(BS_STREAK_FAILED, 1);
    cr_expect_eq(BS_STREAK_NOTHING_VERIFIED, 3);
    cr_expect_eq(BS_SAMPLER_STRATIFIED, 0);
    cr_expect_eq(BS_SAMPLER_SOBOL, 1);
    cr_expect_eq(BS_SAMPLER_JOINT, 2);
    cr_expect_eq(BS_SHUTTER_BOX, 0);
    cr_expect_eq(BS_SHUTTER_TRAPEZOID, 1);
    cr_expect_eq(BS_SHUTTER_POINTS, 2);
    static const struct {
        unsigned bit;
        const char *name;
    } flags[] = {{BS_FLAG_OCCLUDED, "occluded"},         {BS_FLAG_CURVED, "curved"},
                 {BS_FLAG_LEAVES_FRAME, "leaves_frame"}, {BS_FLAG_SATURATED, "saturated"},
                 {BS_FLAG_NOT_FOUND, "not_found"},       {BS_FLAG_SHORT, "shorter_than_ball"},
                 {BS_FLAG_AT_REST, "at_rest"},           {BS_FLAG_PARTLY_AT_REST, "partly_at_rest"},
                 {BS_FLAG_CLIPPED, "clipped"},           {BS_FLAG_FRAGMENTED, "fragmented"},
                 {BS_FLAG_MASS_MISMATCH, "mass_mismatch"}, {BS_FLAG_AXIS_MISMATCH, "axis_mismatch"},
                 {BS_FLAG_BELOW_SLATE, "below_slate"}};
    static const unsigned bits[] = {1u << 0, 1u << 1, 1u << 2, 1u << 3, 1u << 4, 1u << 8, 1u << 9,
                                    1u << 16, 1u << 17, 1u << 18, 1u << 19, 1u << 20, 1u << 21};
    for (size_t i = 0; i < sizeof flags / sizeof *flags; i++) {
        cr_expect_eq(flags[i].bit, bits[i], "%s is bit %#x, not %#x", flags[i].name, flags[i].bit, bits[i]);
        const char *n = bs_streak_flag_name(flags[i].bit);
        cr_expect(n && !strcmp(n, flags[i].name), "bit %#x is named '%s', not '%s'", flags[i].bit, n ? n : "(null)",
                  flags[i].name);
    }
}

/* The reader takes back the names the writer writes: a file with every state by name (unknown
 * last: a ball whose first key has no state keeps none). */
/* The camera's and the renderer's names, as docs/scene-format.md and docs/camera.md give them,
 * each list ending where the function says NULL (Python builds its lists that way). */
static void expect_names(const char *(*name)(int), const char *const *want, const char *what)
{
    int n = 0;
    for (; want[n]; n++) cr_expect_str_eq(name(n), want[n], "%s %d", what, n);
    cr_expect_null(name(n), "%s: one past the last has no name", what);
    cr_expect_null(name(-1), "%s: -1 has no name", what);
}
static const char *preset_name(int i) { return bs_camera_preset_name((bs_camera_preset)i); }
static const char *curve_name(int i) { return bs_shutter_curve_name((bs_shutter_curve)i); }
static const char *direction_name(int i) { return bs_readout_direction_name((bs_readout_direction)i); }
static const char *sampler_name(int i) { return bs_sampler_name((bs_sampler)i); }

Test(api_names, camera_and_sampler_names_are_numbered_as_documented)
{
    static const char *const presets[] = {"none", "broadcast", "overhead", "player", "rack", NULL};
    static const char *const curves[] = {"box", "trapezoid", "points", NULL};
    static const char *const directions[] = {"top_to_bottom", "bottom_to_top", NULL};
    static const char *const samplers[] = {"stratified", "sobol", "joint", NULL};
    cr_expect_eq(BS_PRESET_RACK, 4);
    cr_expect_eq(BS_SHUTTER_POINTS, 2);
    cr_expect_eq(BS_READOUT_BOTTOM_TO_TOP, 1);
    cr_expect_eq(BS_SAMPLER_JOINT, 2);
    expect_names(preset_name, presets, "preset");
    expect_names(curve_name, curves, "shutter curve");
    expect_names(direction_name, directions, "readout direction");
    expect_names(sampler_name, samplers, "sampler");
}

Test(api_names, the_trajectory_reader_reads_every_state_name_the_writer_writes)
{
    char *dir = tu_tempdir();
    char text[1024] = "ball,t,x,y,z,qw,qx,qy,qz,state\n";
    static const int order[6] = {0, 1, 2, 3, 4, -1};
    for (int i = 0; i < 6; i++) {
        char row[160];
        snprintf(row, sizeof row, "0,%d,0,0,0.028575,1,0,0,0,%s\n", i, bs_state_name((bs_state)order[i]));
        strcat(text, row);
    }
    char *path = tu_write_file(dir, "t.csv", text);
    bs_traj *t = NULL;
    bs_error err;
    cr_assert_eq(bs_traj_read(path, &t, &err), BS_OK, "%s", err.message);
    bs_key rows[8];
    cr_assert_eq(bs_traj_copy_rows(t, rows, 8), 6);
    for (int i = 0; i < 6; i++) cr_expect_eq(rows[i].state, order[i], "row %d: state %d", i, rows[i].state);
    char out[1024];
    snprintf(out, sizeof out, "%s/u.csv", dir);
    cr_assert_eq(bs_traj_write(t, out, NULL, &err), BS_OK, "%s", err.message);
    char *back = tu_read_file(out);
    cr_assert(back);
    for (int s = 0; s <= 4; s++) {
        char want[40];
        snprintf(want, sizeof want, ",%s\n", bs_state_name((bs_state)s));
        cr_expect(strstr(back, want), "'%s' is not written back:\n%s", want, back);
    }
    bs_traj_free(t);
    free(back);
    unlink(out);
    unlink(path);
    rmdir(dir);
    free(path);
    free(dir);
}
