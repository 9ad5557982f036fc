/* spell.c: the word a user likely meant (spell.h). */
#include "spell.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { LONGEST = 64, MAX_EDITS = 2, MAX_OPTIONS = 64 };

/* Edit distance of A and B (optimal string alignment: insertions,
 * deletions, substitutions, and swaps of neighbours each one edit), or
 * MAX_EDITS + 1 where it is more: how far a typo took a word. */
static int distance(const char *a, const char *b)
{
    int la = (int)strlen(a), lb = (int)strlen(b);
    int d[LONGEST + 1][LONGEST + 1];
    if (la > LONGEST || lb > LONGEST || abs(la - lb) > MAX_EDITS)
        return MAX_EDITS + 1;
    for (int i = 0; i <= la; i++)
        d[i][0] = i;
    for (int j = 0; j <= lb; j++)
        d[0][j] = j;
    for (int i = 1; i <= la; i++)
        for (int j = 1; j <= lb; j++) {
            int ca = tolower((unsigned char)a[i - 1]), cb = tolower((unsigned char)b[j - 1]);
            int v = d[i - 1][j - 1] + (ca != cb);
            if (d[i - 1][j] + 1 < v)
                v = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < v)
                v = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && ca == tolower((unsigned char)b[j - 2]) &&
                tolower((unsigned char)a[i - 2]) == cb && d[i - 2][j - 2] + 1 < v)
                v = d[i - 2][j - 2] + 1;
            d[i][j] = v;
        }
    return d[la][lb];
}

const char *sv_spell_nearest(const char *word, const char *const *choices)
{
    const char *best = NULL;
    int bd = MAX_EDITS + 1, ties = 0;
    for (int i = 0; choices[i]; i++) {
        int dist = distance(word, choices[i]);
        if (dist < bd) {
            bd = dist;
            best = choices[i];
            ties = 0;
        } else if (dist == bd) {
            ties++;
        }
    }
    /* a word's typos are few of its letters: one in a word of three ("fitt"
     * for fit), two in one of six ("--devcei" for --device), and "ks" is no
     * misspelling of any key */
    if (!best || ties || bd > MAX_EDITS || (int)strlen(best) < 3 * bd)
        return NULL;
    return best;
}

const char *sv_spell_option(const char *word, const char *text, char *out, size_t n)
{
    char names[MAX_OPTIONS][LONGEST + 1];
    const char *choices[MAX_OPTIONS + 1];
    int k = 0;
    for (const char *s = strstr(text, "--"); s && k < MAX_OPTIONS; s = strstr(s, "--")) {
        size_t len = 2;
        while (islower((unsigned char)s[len]) || (s[len] == '-' && islower((unsigned char)s[len + 1])))
            len++;
        if (len > 2 && len <= LONGEST && (s == text || !isalnum((unsigned char)s[-1]))) {
            int seen = 0;
            memcpy(names[k], s, len);
            names[k][len] = '\0';
            for (int i = 0; i < k; i++)
                seen |= !strcmp(names[i], names[k]);
            if (!seen) {
                choices[k] = names[k];
                k++;
            }
        }
        s += len;
    }
    choices[k] = NULL;
    const char *near = sv_spell_nearest(word, choices);
    if (!near || !n)
        return NULL;
    snprintf(out, n, "%s", near);
    return out;
}

/* The name in folder DIR nearest BASE (itself where it is there), into
 * OUT: 1, or 0 where none is near or DIR cannot be read. */
static int near_in_dir(const char *dir, const char *base, char *out, size_t n)
{
    enum { MAX_FILES = 4096 };
    DIR *d = opendir(dir);
    int found = 0;
    if (!d)
        return 0;
    char **names = calloc(MAX_FILES + 1, sizeof *names);   /* NULL-terminated */
    int k = 0;
    for (struct dirent *e; names && k < MAX_FILES && (e = readdir(d));) {
        /* Hidden files are no guess for a visible name, but ".." is kept so
         * that a path going back up below a misspelt folder ("shtos/../x",
         * looked for in "shots") finds it as it is. */
        if (e->d_name[0] == '.' && strcmp(e->d_name, ".."))
            continue;
        if (!(names[k] = strdup(e->d_name)))
            break;
        if (!strcmp(names[k], base))   /* there as it is */
            found = 1;
        k++;
    }
    closedir(d);
    const char *near = found ? base : names ? sv_spell_nearest(base, (const char *const *)names) : NULL;
    if (near) {
        snprintf(out, n, "%s", near);
        found = 1;
    }
    for (int i = 0; i < k; i++)
        free(names[i]);
    free(names);
    return found;
}

/* PATH's likeliest spelling into OUT: each folder on the way as it is
 * where it exists, else the nearest name beside it; 1, or 0 where a part
 * has none near.  DEPTH bounds the folders looked into. */
static int spell_path(const char *path, char *out, size_t n, int depth)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    char dir[4096], name[1024];
    if (depth > 16 || !base[0] || strlen(base) >= sizeof name)
        return 0;
    if (!slash) {
        snprintf(dir, sizeof dir, ".");
    } else if (slash == path) {
        snprintf(dir, sizeof dir, "/");
    } else {
        char given[4096];
        if ((size_t)(slash - path) >= sizeof given)
            return 0;
        snprintf(given, sizeof given, "%.*s", (int)(slash - path), path);
        DIR *d = opendir(given);
        if (d) {
            closedir(d);
            snprintf(dir, sizeof dir, "%s", given);
        } else if (!spell_path(given, dir, sizeof dir, depth + 1)) {
            return 0;
        }
    }
    if (!near_in_dir(dir, base, name, sizeof name))
        return 0;
    if (!slash)
        snprintf(out, n, "%s", name);
    else
        snprintf(out, n, "%s/%s", slash == path ? "" : dir, name);
    return 1;
}

/* Whether A and B differ only in digits: another file of a numbered series
 * (capture_07.png for a capture_08.png not taken), no misspelling. */
static int digits_apart(const char *a, const char *b)
{
    if (strlen(a) != strlen(b))
        return 0;
    for (; *a; a++, b++)
        if (*a != *b && !(isdigit((unsigned char)*a) && isdigit((unsigned char)*b)))
            return 0;
    return 1;
}

const char *sv_spell_file(const char *path, char *out, size_t n)
{
    char guess[4096];
    if (!n || !spell_path(path, guess, sizeof guess, 0) || digits_apart(guess, path))
        return NULL;
    snprintf(out, n, "%s", guess);
    return out;
}

const char *sv_spell_open_hint(const char *path, int err, char *out, size_t n)
{
    char guess[4096];
    if (!n)
        return "";
    out[0] = '\0';
    /* Only a path not found can be a typo; a file unreadable or a folder
     * denied is where the user meant. */
    if (err == ENOENT && sv_spell_file(path, guess, sizeof guess))
        snprintf(out, n, " (did you mean '%s'?)", guess);
    return out;
}
