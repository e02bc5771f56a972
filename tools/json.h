/* json.h -- a small JSON writer: objects and arrays nested up to
 * JSON_DEPTH, one member per line, indented; non-finite numbers as null. */
#ifndef KHSPH_TOOLS_JSON_H
#define KHSPH_TOOLS_JSON_H

#include <stdio.h>

#define JSON_DEPTH 16

typedef struct json {
    FILE *f;
    int depth;
    char open[JSON_DEPTH]; /* '{' or '[' per level */
    int count[JSON_DEPTH]; /* members written per level */
    int inline_[JSON_DEPTH]; /* 1: this level on one line */
} json;

void json_init(json *j, FILE *f);
/* key is the member name inside an object, NULL inside an array or at the
 * top.  An inline object or array is written on one line. */
void json_object(json *j, const char *key, int inline_);
void json_array(json *j, const char *key, int inline_);
void json_end(json *j); /* closes the innermost object or array */
void json_number(json *j, const char *key, double v);
void json_integer(json *j, const char *key, long long v);
void json_string(json *j, const char *key, const char *s);
void json_null(json *j, const char *key);
/* 0 when everything was written (ferror clear, every level closed) */
int json_finish(json *j);

#endif
