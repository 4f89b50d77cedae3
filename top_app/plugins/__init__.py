"""The user's own components, named ``module:Class`` by a mission or a variant: a detector, a
grasp chooser, a planner. :mod:`top_app.plugins.protocols` says what each must offer;
:mod:`top_app.plugins.loading` imports, builds and checks them (a bad one is a mission error,
exit 2, naming the setting and what is missing)."""
