// Being written (issue 14); this placeholder keeps the build whole meanwhile.
