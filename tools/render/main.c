/* breakshot-render — render a scene with motion blur.
 *
 * Exit status: 0 success, 1 failure while rendering or writing, 2 bad usage or bad input, or an
 * output folder that does not exist or cannot take files, found before any rendering (the output
 * is then never created and an existing file is left as it was).
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

#include "breakshot/breakshot.h"
#include "fileio.h"
#include "number.h"

#define PROG "breakshot-render"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: " PROG " SCENE -o OUT [options]\n"
            "\n"
            "Ray-trace SCENE (a YAML scene file) with motion blur into OUT. Every camera sample gets a\n"
            "time in [open, open + shutter); each ball is posed where its keyframes put it at that time;\n"
            "a scene with a shot: is simulated first (as breakshot-sim would) unless --traj is given.\n"
            "The format follows OUT's extension: .exr (linear float), .png or .jpg (sRGB 8-bit), .ppm,\n"
            ".mp4 (H.264 video of the --frames, through OpenCV and FFmpeg), .gif (animated, through\n"
            "OpenImageIO). With camera.sensor the 8-bit\n"
            "outputs and the video go through the sensor (noise, tone curve); the EXR stays linear.\n"
            "\n"
            "options:\n"
            "  -o, --output OUT     image to write (required; repeat it to write several formats)\n"
            "      --traj CSV       pose the balls from a trajectory written by breakshot-sim\n"
            "      --open T         time the shutter opens, s (default: the scene's)\n"
            "      --shutter S      how long the shutter stays open, s; 0 renders the instant --open\n"
            "      --spp N          samples per pixel (default: the scene's, 144 if unset)\n"
            "      --size WxH       image size in pixels (default: the scene's)\n"
            "      --threads N      worker threads (default: all cores); the image does not depend on it\n"
            "      --seed N         sampling seed (default 1)\n"
            "      --aov coverage   also write per-ball coverage channels cov.N (needs an .exr output)\n"
            "      --clean-plate    leave out every ball whose centre moves while the shutter is open\n"
            "                       (balls at rest stay): the background for breakshot-streak --plate;\n"
            "                       render it with the image's seed, spp and size\n"
            "      --frames N       render N frames, frame i with the shutter opening at open + i / fps;\n"
            "                       each OUT must then hold a frame-number field such as %%04d, except\n"
            "                       a video (.mp4), which gets every frame\n"
            "      --fps F          frames per second for --frames and videos (default: camera.fps, 60)\n"
            "      --shutter-angle A  exposure as a shutter angle in degrees, (0, 360]: A / 360 / fps s\n"
            "      --readout S      rolling shutter: the last row opens S seconds after the first\n"
            "                       (default: camera.rolling_shutter; 0: a global shutter)\n"
            "      --video-fps F    playback rate written into a video (default: --fps; lower: slow motion)\n"
            "      --no-sensor      ignore camera.sensor: 8-bit files are the plain sRGB encoding\n"
            "      --sensor-exr     the EXR gets the sensor's noisy linear output, not the radiance\n"
            "      --quality Q      JPEG quality 1..100 (default: camera.sensor.quality, 95)\n"
            "      --sampler KIND   stratified (default: 12x12 jittered pixel strata for 144 spp, time\n"
            "                       strata shuffled against them) or sobol (Owen-scrambled Sobol over\n"
            "                       pixel position and time jointly) or joint (12x12 strata whose time\n"
            "                       strata form a Latin square: position and time stratified together)\n"
            "      --set KEY=VALUE  set a scene key (docs/scene-format.md; breakshot-sim --list-keys),\n"
            "                       as a study varies it: --set camera.sensor.electrons=50\n"
            "  -q, --quiet          no progress on the terminal\n"
            "  -h, --help           this help\n"
            "  -V, --version        the version\n"
            "\n"
            "Exit status: 0 success, 1 render or write failure, 2 bad usage or bad input, or an output\n"
            "folder that does not exist or cannot take files (found before any rendering; nothing is\n"
            "written).\n");
}

static int bad_usage(const char *fmt, const char *arg)
{
    fprintf(stderr, PROG ": ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n(see " PROG " --help)\n");
    return 2;
}

/* A flag's bad value: the library's message (bs_settings_set) after the flag. */
static int bad_setting(const char *flag, const char *msg)
{
    fprintf(stderr, PROG ": --%s: %s\n(see " PROG " --help)\n", flag, msg);
    return 2;
}


/* Progress on the terminal: the percentage as it grows, a line end at 100 %. */
static void show_progress(void *user, const char *stage, double fraction)
{
    (void)user;
    if (fraction >= 1.0) {
        fprintf(stderr, "\r%s: 100%%\n", stage);
    } else {
        fprintf(stderr, "\r%s: %3d%%", stage, (int)(100.0 * fraction));
        fflush(stderr);
    }
}

/* Render one image with def d and write it to every name; 0, or the exit status of a failure
 * (reported). */
#define MAX_OUT 8

static int render_and_write(const bs_scene *s, const bs_render_def *d, const char *const *names, int nout,
                            const bs_develop_def *dev, bs_video *video)
{
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    bs_error e;
    bs_image img;
    if (bs_render(s, d, &img, &e) != BS_OK) {
        fprintf(stderr, PROG ": %s\n", e.message);
        /* an image larger than the machine's memory, or a shutter curve longer than the exposure,
         * is bad input, found before any work */
        return e.status == BS_ERR_LIMIT || e.status == BS_ERR_INPUT ? 2 : 1;
    }
    clock_gettime(CLOCK_MONOTONIC, &b);
    if (d->progress && d->clean_plate) {
        char left[BS_MAX_BALLS * 4 + 8] = "";
        for (int k = 0; k < img.nleft_out; k++) {
            size_t used = strlen(left);
            snprintf(left + used, sizeof left - used, "%s%d", used ? ", " : "", img.left_out[k]);
        }
        fprintf(stderr, "clean plate: left out %s\n", left[0] ? left : "no ball (none moves)");
    }
    /* every output to a temporary file first; commit them together, or none */
    int rc = bs_image_write_developed(s, dev, d->open, names, nout, &img, video, &e) == BS_OK ? 0 : 1;
    if (rc) fprintf(stderr, PROG ": %s\n", e.message);
    if (rc == 0 && d->progress)
        for (int i = 0; i < nout; i++)
            if (!bs_is_video_path(names[i])) fprintf(stderr, "wrote %s (%dx%d, %d spp, shutter %g s at %g s) in %.2f s\n", names[i], d->width,
                    d->height, d->spp, d->shutter, d->open,
                    (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec));
    bs_image_free(&img);
    return rc;
}

/* Does pattern hold exactly one frame-number field "%d" or "%0Nd" and no other '%'? */
static int frame_pattern_ok(const char *pattern)
{
    int fields = 0;
    for (const char *p = pattern; *p; p++) {
        if (*p != '%') continue;
        p++;
        while (*p >= '0' && *p <= '9') p++;
        if (*p != 'd') return 0;
        fields++;
    }
    return fields == 1;
}

/* pattern with its frame field replaced by f (the user's text is never a printf format). */
static void frame_name(const char *pattern, long f, char *out, size_t n)
{
    const char *pc = strchr(pattern, '%');
    const char *q = pc + 1;
    int width = 0;
    while (*q >= '0' && *q <= '9') width = width * 10 + (*q++ - '0');
    if (width > 12) width = 12;
    snprintf(out, n, "%.*s%0*ld%s", (int)(pc - pattern), pattern, width, f, q + 1);
}

static const struct option *flag_options;

/* The long name of option character c (for messages). */
static const char *flag_name(int c)
{
    for (const struct option *o = flag_options; o && o->name; o++)
        if (o->val == c) return o->name;
    return "?";
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, 0, 'o'}, {"traj", required_argument, 0, 't'},
        {"open", required_argument, 0, 'O'},   {"shutter", required_argument, 0, 'S'},
        {"spp", required_argument, 0, 'n'},    {"size", required_argument, 0, 'z'},
        {"threads", required_argument, 0, 'j'}, {"seed", required_argument, 0, 's'},
        {"aov", required_argument, 0, 'a'},    {"quiet", no_argument, 0, 'q'},
        {"sampler", required_argument, 0, 'm'}, {"frames", required_argument, 0, 'F'},
        {"fps", required_argument, 0, 'R'},    {"clean-plate", no_argument, 0, 'P'},
        {"shutter-angle", required_argument, 0, 'A'}, {"readout", required_argument, 0, 'r'},
        {"no-sensor", no_argument, 0, 'N'},   {"sensor-exr", no_argument, 0, 'E'},
        {"quality", required_argument, 0, 'Q'}, {"video-fps", required_argument, 0, 'W'},
        {"set", required_argument, 0, 'K'},
        {"help", no_argument, 0, 'h'},         {"version", no_argument, 0, 'V'},
        {0, 0, 0, 0},
    };
    flag_options = longopts;
    fileio_install_signal_cleanup();
    const char *outs[MAX_OUT];
    int nout = 0;
    const char *traj_path = NULL;
    /* every render setting by its library name (bs_settings: the names and checks a study's
       render: section and Python share) */
    bs_settings st = bs_settings_none();
    bs_error se;
    double video_fps = NAN;
    int quiet = 0;
    enum { MAX_SET = 64 };
    const char *set_keys[MAX_SET], *set_values[MAX_SET];
    char *set_buf[MAX_SET];
    int nset = 0;
    int c;
    opterr = 0;
/* a flag's value through bs_settings_set, its message after the flag's own name */
#define SETTING(name, value)                                                                                           \
    do {                                                                                                               \
        if (bs_settings_set(&st, name, value, &se) != BS_OK) return bad_setting(flag_name(c), se.message);           \
    } while (0)
    while ((c = getopt_long(argc, argv, ":o:qhV", longopts, NULL)) != -1) {
        switch (c) {
        case 'o':
            if (nout == MAX_OUT) return bad_usage("at most %s outputs", "8");
            outs[nout++] = optarg;
            break;
        case 't': traj_path = optarg; break;
        case 'O': SETTING("open", optarg); break;
        case 'S': SETTING("shutter", optarg); break;
        case 'n': SETTING("spp", optarg); break;
        case 'z': SETTING("size", optarg); break;
        case 'j':
            if (!strcmp(optarg, "0")) return bad_usage("--threads: expected a whole number from 1 to 1024, got '%s'", optarg);
            SETTING("threads", optarg);
            break;
        case 's': SETTING("seed", optarg); break;
        case 'a':
            if (strcmp(optarg, "coverage") != 0) return bad_usage("--aov: the only output is 'coverage', got '%s'", optarg);
            SETTING("coverage", "true");
            break;
        case 'm': SETTING("sampler", optarg); break;
        case 'F': SETTING("frames", optarg); break;
        case 'R': SETTING("fps", optarg); break;
        case 'A': SETTING("shutter_angle", optarg); break;
        case 'r': SETTING("readout", optarg); break;
        case 'Q': SETTING("quality", optarg); break;
        case 'W':
            if (num_parse_str(optarg, &video_fps) != NUM_OK || !(video_fps > 0 && video_fps <= 1000))
                return bad_usage("--video-fps: expected a playback rate in (0, 1000] frames per second, got '%s'", optarg);
            break;
        case 'N': SETTING("sensor", "false"); break;
        case 'E': SETTING("sensor_exr", "true"); break;
        case 'P': SETTING("clean_plate", "true"); break;
        case 'q': quiet = 1; break;
        case 'K': {
            const char *eq = strchr(optarg, '=');
            if (!eq || eq == optarg) return bad_usage("--set: '%s' is not KEY=VALUE", optarg);
            if (nset == MAX_SET) return bad_usage("--set: more than 64 keys set ('%s')", optarg);
            set_buf[nset] = strdup(optarg);
            if (!set_buf[nset]) return fprintf(stderr, PROG ": out of memory\n"), 1;
            set_buf[nset][eq - optarg] = '\0';
            set_keys[nset] = set_buf[nset];
            set_values[nset] = set_buf[nset] + (eq - optarg) + 1;
            nset++;
            break;
        }
        case 'h': usage(stdout); return 0;
        case 'V': printf(PROG " %s\n", BREAKSHOT_VERSION); return 0;
        case ':': return bad_usage("option %s needs a value", argv[optind - 1]);
        default: return bad_usage("unknown option '%s'", argv[optind - 1]);
        }
    }
    if (optind >= argc) return bad_usage("%s", "missing SCENE");
    if (optind + 1 < argc) return bad_usage("unexpected argument '%s'", argv[optind + 1]);
    if (!nout) return bad_usage("%s", "missing -o OUT");
    const char *scene_path = argv[optind];
    int any_exr = 0;
    for (int i = 0; i < nout; i++) {
        const char *ext = fileio_ext(outs[i]);
        if (strcasecmp(ext, "exr") && strcasecmp(ext, "png") && strcasecmp(ext, "jpg") && strcasecmp(ext, "jpeg") &&
            strcasecmp(ext, "ppm") && strcasecmp(ext, "mp4") && strcasecmp(ext, "gif"))
            return bad_usage("%s: the output must end in .exr, .png, .jpg, .ppm, .mp4 or .gif", outs[i]);
        any_exr |= !strcasecmp(ext, "exr");
    }
    const int frames_given = (st.given & BS_SET_FRAMES) != 0;
    const long frames = st.frames;
    if (st.coverage && !any_exr) return bad_usage("%s: --aov coverage needs an .exr output", outs[0]);
    int nvideo = 0;
    for (int i = 0; i < nout; i++) nvideo += bs_is_video_path(outs[i]);
    if (nvideo > 1) return bad_usage("%s: at most one video output", outs[0]);
    for (int i = 0; i < nout; i++) {
        if (bs_is_video_path(outs[i])) {
            if (strchr(outs[i], '%')) return bad_usage("%s: a video holds every frame: no frame-number field", outs[i]);
            continue;
        }
        if (frames_given && !frame_pattern_ok(outs[i]))
            return bad_usage("%s: with --frames the output needs one frame-number field such as %%04d", outs[i]);
        if (!frames_given && strchr(outs[i], '%'))
            return bad_usage("%s: a frame-number field needs --frames", outs[i]);
    }

    char err[1024];
    for (int i = 0; i < nout; i++)
        if (fileio_check_writable(outs[i], err, sizeof err) != 0) {
            fprintf(stderr, PROG ": %s\n", err);
            return 2;
        }
    bs_error e;
    bs_scene *s;
    bs_status lrc = bs_scene_load_set(scene_path, nset, set_keys, set_values, &s, &e);
    for (int i = 0; i < nset; i++) free(set_buf[i]);
    if (lrc != BS_OK) {
        fprintf(stderr, "breakshot-render: %s\n", e.message);
        return e.status == BS_ERR_NOMEM ? 1 : 2;
    }
    bs_traj *t = NULL;
    if (traj_path && (bs_traj_read(traj_path, &t, &e) != BS_OK || bs_traj_check_scene(t, s, &e) != BS_OK)) {
        fprintf(stderr, "breakshot-render: %s\n", e.message);
        bs_traj_free(t);
        bs_scene_free(s);
        return e.status == BS_ERR_NOMEM ? 1 : 2;
    }
    if (!t && bs_scene_get_info(s).has_shot) { /* the scene's shot, simulated as breakshot-sim would */
        bs_sim_def sd = bs_sim_def_default(s);
        bs_status sst = bs_simulate(s, &sd, &t, NULL, &e);
        if (sst != BS_OK) {
            fprintf(stderr, PROG ": %s: simulating its shot: %s\n", scene_path, e.message);
            bs_traj_free(t);
            bs_scene_free(s);
            return sst == BS_ERR_INPUT ? 2 : 1;
        }
    }
    bs_render_def d;
    bs_develop_def dev;
    int rc = 0;
    if (bs_settings_apply(s, &st, 0, &d, &dev, &e) != BS_OK) {
        /* "either shutter or shutter_angle", "open + shutter": named by the flags */
        fprintf(stderr, PROG ": %s\n", !strncmp(e.message, "give either", 11)
                                           ? "give either --shutter or --shutter-angle, not both"
                                       : !strncmp(e.message, "open + shutter", 14) ? "--open + --shutter is not a finite time"
                                                                                   : e.message);
        rc = 2;
    }
    d.traj = t;
    if (!quiet && isatty(STDERR_FILENO)) d.progress = show_progress;
    const double fps = (st.given & BS_SET_FPS) ? st.fps : bs_scene_get_info(s).fps;
    /* a video: its encoder is opened now, before anything is rendered */
    const char *video_path = NULL;
    bs_video *video = NULL;
    for (int i = 0; i < nout; i++)
        if (bs_is_video_path(outs[i])) video_path = outs[i];
    if (rc == 0 && video_path &&
        bs_video_open(video_path, isnan(video_fps) ? fps : video_fps, d.width, d.height, &video, &e) != BS_OK) {
        fprintf(stderr, PROG ": %s\n", e.message);
        rc = e.status == BS_ERR_IO || e.status == BS_ERR_NOMEM ? 1 : 2; /* a full disk is no bad input */
    }
    for (long f = 0; f < frames && rc == 0; f++) {
        bs_render_def df = d;
        const char *names[MAX_OUT];
        char storage[MAX_OUT][4096];
        for (int i = 0; i < nout; i++) {
            if (frames_given && !bs_is_video_path(outs[i])) {
                frame_name(outs[i], f, storage[i], sizeof storage[i]);
                names[i] = storage[i];
            } else {
                names[i] = outs[i];
            }
        }
        if (frames_given) {
            if (bs_settings_apply(s, &st, f, &df, NULL, &e) != BS_OK) {
                fprintf(stderr, PROG ": %s\n", e.message);
                rc = 2;
                break;
            }
            df.traj = t;
            df.progress = d.progress;
            if (d.progress) fprintf(stderr, "frame %ld/%ld (t = %.4f s)\n", f + 1, frames, df.open);
        }
        rc = render_and_write(s, &df, names, nout, &dev, video);
    }
    if (video) {
        if (bs_video_close(video, rc == 0, &e) != BS_OK && rc == 0) {
            fprintf(stderr, PROG ": %s\n", e.message);
            rc = 1;
        } else if (rc == 0 && d.progress) {
            fprintf(stderr, "wrote %s (%ld frames at %g fps)\n", video_path, frames, fps);
        }
    }
    bs_traj_free(t);
    bs_scene_free(s);
    return rc;
}
