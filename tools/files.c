/* files.c -- atomic text files and folders for the tools. */
#include "files.h"

#include "tool.h"

#include <errno.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int write_atomic(const char *path, int (*fill)(FILE *f, const void *ctx), const void *ctx,
                 char *err, size_t errlen)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f) {
        tool_error(err, errlen, "cannot create '%s': %s", tmp, strerror(errno));
        return -1;
    }
    int bad = fill(f, ctx) != 0;
    bad |= fflush(f) != 0;
    bad |= fsync(fileno(f)) != 0;
    int e = errno;
    bad |= fclose(f) != 0;
    if (bad) {
        unlink(tmp);
        tool_error(err, errlen, "cannot write '%s': %s", tmp, strerror(e ? e : EIO));
        return -1;
    }
    if (rename(tmp, path) != 0) {
        e = errno;
        unlink(tmp);
        tool_error(err, errlen, "cannot rename '%s' to '%s': %s", tmp, path, strerror(e));
        return -1;
    }
    return 0;
}

int ensure_dir(const char *path, char *err, size_t errlen)
{
    /* create the parents first, as mkdir -p */
    char parent[4096];
    snprintf(parent, sizeof parent, "%s", path);
    char *slash = strrchr(parent, '/');
    while (slash && slash > parent && slash[1] == '\0') { /* trailing slashes */
        *slash = '\0';
        slash = strrchr(parent, '/');
    }
    if (slash && slash > parent) {
        *slash = '\0';
        struct stat ps;
        if (stat(parent, &ps) != 0 && ensure_dir(parent, err, errlen) != 0)
            return -1;
    }
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return 0;
        tool_error(err, errlen, "'%s' exists and is not a folder", path);
        return -1;
    }
    if (mkdir(path, 0777) != 0) {
        tool_error(err, errlen, "cannot create folder '%s': %s", path, strerror(errno));
        return -1;
    }
    return 0;
}
