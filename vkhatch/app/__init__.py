"""The applications built on the library: the command line (cli), turntables (animation),
batches (batch) and the tone study (tone). Nothing else in vkhatch imports them."""
