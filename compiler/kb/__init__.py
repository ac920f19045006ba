"""The knowledge base: RoboEarth's shared store of recipes, object models,
environment maps and robot self-models, in a real RDF store (an embedded
pyoxigraph store on disk, or any SPARQL 1.1 server) behind one interface.
`layout` is the dataset layout every part agrees on."""
