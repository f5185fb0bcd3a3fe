"""A permissive stand-in for paraview.simple (see __init__.py).

Proxies accept any property; the few calls whose results the script uses return plausible
values: TimestepValues, CellData[...].GetRange(), FieldData["eps_range"].GetRange().
"""


class _ArrayInfo:
    def GetRange(self, component=0):
        return (-0.005, 0.002)


class _CellData:
    def __getitem__(self, name):
        return _ArrayInfo()


class _FieldData:
    def __getitem__(self, name):
        if name != "eps_range":
            raise KeyError(name)
        return _FieldValue()


class _FieldValue:
    def GetRange(self, component=0):
        return (0.004, 0.004)


class _Proxy:
    def __init__(self, kind, **props):
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "props", dict(props))
        object.__setattr__(self, "TimestepValues", [0.0, 0.5])
        object.__setattr__(self, "CellData", _CellData())
        object.__setattr__(self, "FieldData", _FieldData())

    def __setattr__(self, name, value):
        self.props[name] = value

    def __getattr__(self, name):
        if name in self.props:
            return self.props[name]

        def method(*args, **kwargs):
            return _Proxy(name)

        return method


def PVDReader(FileName=None, **props):
    print("PVDReader %s" % FileName)
    return _Proxy("PVDReader", FileName=FileName, **props)


def Threshold(Input=None, **props):
    return _Proxy("Threshold", Input=Input, **props)


def RenameSource(name, proxy=None):
    pass


def GetActiveViewOrCreate(kind):
    return _Proxy(kind)


def Show(source=None, view=None, **props):
    return _Proxy("Representation", **props)


def ColorBy(rep=None, value=None, **props):
    pass


def GetColorTransferFunction(name, **props):
    return _Proxy("LUT", **props)


def GetOpacityTransferFunction(name, **props):
    return _Proxy("PWF", **props)


def GetScalarBar(lut, view=None):
    return _Proxy("ScalarBar")


def GetAnimationScene():
    return _Proxy("AnimationScene")


def ResetCamera(view=None):
    pass


def Render(view=None):
    pass
