/* spell.c: the word a user likely meant (spell.h). */
#include "spell.h"

#include <ctype.h>
#include <dirent.h>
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

const char *sv_spell_file(const char *path, char *out, size_t n)
{
    enum { MAX_FILES = 4096 };
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    char dir[4096];
    int found = 0;
    if (!base[0] || !n)
        return NULL;
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == path)
        snprintf(dir, sizeof dir, "/");
    else if ((size_t)(slash - path) < sizeof dir)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    else
        return NULL;
    DIR *d = opendir(dir);
    if (!d)
        return NULL;
    char **names = calloc(MAX_FILES + 1, sizeof *names);   /* NULL-terminated */
    int k = 0;
    for (struct dirent *e; names && k < MAX_FILES && (e = readdir(d));) {
        if (e->d_name[0] == '.')
            continue;
        if (!(names[k] = strdup(e->d_name)))
            break;
        k++;
    }
    closedir(d);
    const char *near = names ? sv_spell_nearest(base, (const char *const *)names) : NULL;
    if (near) {
        snprintf(out, n, "%.*s%s", (int)(base - path), path, near);
        found = 1;
    }
    for (int i = 0; i < k; i++)
        free(names[i]);
    free(names);
    return found ? out : NULL;
}
