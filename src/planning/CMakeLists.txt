monoquad_module(planning LIBS monoquad_common)
