/* test_spell: the guesses at what a misspelt word meant (src/spell.c),
 * each against what a reader would call the typo:
 *   one edit (a letter put in, left out, changed, or two neighbours
 *   swapped) finds the word, letters compared without case;
 *   two edits find a word of six letters or more, not a shorter one;
 *   three edits find nothing; nor does a tie between two choices;
 *   options are read from a --help text, each once;
 *   a path not found is corrected folder by folder, and a file of a
 *   numbered series that differs only in digits is no guess, and only a
 *   path not found (ENOENT) is given one in a message. */
#include "testutil.h"
#include "../src/spell.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static int fails, count;

static void expect(const char *what, const char *got, const char *want)
{
    count++;
    if ((got == NULL) != (want == NULL) || (got && strcmp(got, want))) {
        printf("FAIL: %s: got %s, want %s\n", what, got ? got : "none", want ? want : "none");
        fails++;
    } else {
        printf("ok: %s: %s\n", what, got ? got : "none");
    }
}

static void touch(const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        perror(path);
        exit(99);
    }
    fclose(f);
}

int main(void)
{
    static const char *const keys[] = {"loops", "lanes", "tolerance", "staged_tolerance", "ks_max",
                                       "precision", "fit", "p", NULL};
    test_workdir("test_spell");
    expect("a letter left out", sv_spell_nearest("loop", keys), "loops");
    expect("a letter put in", sv_spell_nearest("tolerrance", keys), "tolerance");
    expect("a letter changed", sv_spell_nearest("precisoon", keys), "precision");
    expect("neighbours swapped", sv_spell_nearest("laens", keys), "lanes");
    expect("another case", sv_spell_nearest("KS_MAX", keys), "ks_max");
    expect("two edits, nine letters", sv_spell_nearest("tolerace_", keys), "tolerance");
    expect("two edits, three letters", sv_spell_nearest("fxx", keys), NULL);
    expect("one edit, three letters", sv_spell_nearest("fitt", keys), "fit");
    expect("three edits", sv_spell_nearest("tlrnce", keys), NULL);
    expect("one letter: no guess", sv_spell_nearest("q", keys), NULL);
    expect("a tie", sv_spell_nearest("lopes", keys), NULL);   /* loops and lanes, two edits each */
    expect("the word itself", sv_spell_nearest("lanes", keys), "lanes");

    char out[256];
    const char *help = "usage: svbrdf fit CONFIG [--device SEL] [--out DIR]\n"
                       "  --device SEL   as for --device of synth\n  --dry-run      check\n";
    expect("an option of a --help text", sv_spell_option("--devcie", help, out, sizeof out), "--device");
    expect("an option far from all", sv_spell_option("--xyzzy", help, out, sizeof out), NULL);
    expect("no text", sv_spell_option("--out", "", out, sizeof out), NULL);

    mkdir("shots", 0755);
    touch("shots/capture_00.png");
    touch("shots/shot_1.png");
    touch("fit.json");
    expect("a file name", sv_spell_file("shots/captrue_00.png", out, sizeof out), "shots/capture_00.png");
    expect("a folder", sv_spell_file("shtos/capture_00.png", out, sizeof out), "shots/capture_00.png");
    expect("a folder and a name", sv_spell_file("shtos/captrue_00.png", out, sizeof out), "shots/capture_00.png");
    expect("no folder", sv_spell_file("fti.json", out, sizeof out), "fit.json");
    expect("digits apart: a shot not taken", sv_spell_file("shots/shot_2.png", out, sizeof out), NULL);
    expect("nothing near", sv_spell_file("shots/unrelated.tif", out, sizeof out), NULL);
    expect("a folder far from all", sv_spell_file("elsewhere/capture_00.png", out, sizeof out), NULL);
    expect("a message's end, not found", sv_spell_open_hint("shtos/capture_00.png", ENOENT, out, sizeof out),
           " (did you mean 'shots/capture_00.png'?)");
    expect("a message's end, denied: no guess", sv_spell_open_hint("shtos/capture_00.png", EACCES, out, sizeof out),
           "");
    expect("a message's end, nothing near", sv_spell_open_hint("elsewhere/a.png", ENOENT, out, sizeof out), "");
    printf("test_spell: %d of %d checks failed\n", fails, count);
    return fails ? 1 : 0;
}
