/* explain.c - placeholder, replaced below */
#include "cli.h"
#include "msg.h"
void explain_one(const cli_options *opt, const char *path)
{
    (void)opt;
    msg_error("%s: --explain is not built yet", path);
}
