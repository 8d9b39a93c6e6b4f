/* tool.c -- see tool.h. */
#include <stdio.h>

#include "tool.h"

int tool_die(const char *prog, const char *msg, const char *what)
{
    fprintf(stderr, "%s: %s%s%s\n", prog, msg, what ? ": " : "", what ? what : "");
    return 2;
}
