# filled by its issue
